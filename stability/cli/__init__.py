"""The command-line programs: thin argument parsers over the public library.

Each module parses its arguments and calls the library; errors become one line on
stderr (exit 2 for bad input, 3 for numerical trouble), see :mod:`stability.cli.common`.
:data:`COMMANDS` lists every command (the console scripts of ``pyproject.toml``), which
``python -m stability COMMAND`` also runs.
"""
__all__ = ["chart", "common", "delay", "locus", "map", "provenance", "COMMANDS"]

#: Every command: its console-script name -> (entry point "module:function", what it does).
COMMANDS = {
    "stability-map": ("stability.cli.map:main",
                      "speed sweep, certified roots, exact unstable bands, Sueoka's chart"),
    "stability-locus": ("stability.cli.locus:main",
                        "the encirclement locus and its exact winding count at one speed"),
    "stability-chart": ("stability.cli.chart:main",
                        "speed against one parameter: exact boundaries of the unstable regions"),
    "stability-report": ("reports.cli:main", "the PDF report"),
    "wear-sim": ("simulate.cli:sim_main", "time-domain simulation of the wear at one speed"),
    "wear-study": ("simulate.cli:study_main", "the parameter study of thesis chapter 5"),
    "delay-roots": ("stability.cli.delay:main",
                    "all roots of any delay system in a rectangle, certified, with the count"),
}
