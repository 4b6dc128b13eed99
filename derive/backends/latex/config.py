"""The LaTeX backend: the document a person reads. It has no identifiers of its own to reserve:
names reach it through the document's printer."""
from derive.backends.base import Backend
from derive.backends.latex.model import latex_model

LATEX = Backend("LaTeX", frozenset(), folds_case=False, model=latex_model, outputs=(("latex/robot.tex.j2", "latex/{robot}.tex"),))
