"""The command-line programs: thin argument parsers over the public library.

Each module parses its arguments and calls the library; errors become one line on
stderr (exit 2 for bad input, 3 for numerical trouble), see :mod:`stability.cli.common`.
"""
__all__ = ["chart", "common", "locus", "map"]
