"""S. K. Padhy, "On the dynamics of SCARA robot", Robotics and Autonomous Systems 10 (1992) 71-78:
what the toolkit knows of this one paper, kept apart from the generic derivation.

`document` writes the paper's sections of the SCARA's LaTeX document (its assumptions and
groupings, the recursion in its notation, its torques and Fig. 2, the errata and its claims). The
paper's transcription, errata and figure (derive.padhy1992.paper, derive.padhy1992.errata, derive.padhy1992.figures) are to move
here too.
"""

# The reference, as the title page and the bibliography print it (LaTeX).
AUTHORS = r"S.\,K.~Padhy"
TITLE = "On the dynamics of SCARA robot"
JOURNAL = "Robotics and Autonomous Systems"
VOLUME, YEAR, PAGES = "10", "1992", "71--78"
CITATION = rf"{AUTHORS}, {TITLE}, \emph{{{JOURNAL}}} {VOLUME} ({YEAR}) {PAGES}."
