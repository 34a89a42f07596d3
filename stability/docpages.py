"""The documentation's theory pages, cited by their titles in messages and reports.

A message, a warning or a report page that sends the reader to the theory cites the page
by its title (an installed package has no ``docs/`` folder to point into):
``theory_page("wear-laws")`` is ``the theory page "The wear laws and their linearisation"``.
The titles are the pages' own (``docs/theory/*.rst``; a test keeps the two in step).
"""
from __future__ import annotations

__all__ = ["THEORY_TITLES", "theory_page"]

#: The title of each theory page of the documentation, by its file name.
THEORY_TITLES = {
    "band-edges": "Exact band edges",
    "certification": "What is certified, and how",
    "conventions": "Names, units and root counts",
    "corrections": "Where the thesis is corrected",
    "delay-equation": "The delay equation and time normalised by the rotation",
    "general-loop": "The general wear loop: any vehicle by its K",
    "index": "Theory",
    "magic-formula": "The Magic Formula",
    "outputs": "What the outputs mean",
    "patch": "A finite contact patch",
    "receptance": 'The mechanics as engineers have it: modes, receptances, a continuous rail',
    "tir": "MF-Tyre property files (.tir)",
    "tracks": "Several wear tracks and their modes",
    "tyre-models": "The rigid-ring tyre and the quarter car",
    "wear-laws": "The wear laws and their linearisation",
    "wear-loop": "The wear loop: multiplier, root chain, bounds",
}


def theory_page(name: str) -> str:
    """A theory page of the documentation, cited by its title.

    Parameters
    ----------
    name : str
        The page's name, a key of :data:`THEORY_TITLES` (e.g. ``"wear-laws"``).

    Returns
    -------
    str
        ``the theory page "TITLE"``.
    """
    return f'the theory page "{THEORY_TITLES[name]}"'
