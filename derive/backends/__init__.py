"""The output languages, one subpackage each (config, printer, render model; the templates stay in
the top-level templates/ folder, one subfolder per backend): `BACKENDS` is what a run renders.
Adding a language is a subpackage with its `Backend` and an entry here."""
from derive.backends.base import Backend
from derive.backends.c.config import C
from derive.backends.latex.config import LATEX
from derive.backends.python.config import PYTHON

BACKENDS = (C, PYTHON, LATEX)

__all__ = ["BACKENDS", "C", "LATEX", "PYTHON", "Backend"]
