"""S. K. Padhy, "On the dynamics of SCARA robot", Robotics and Autonomous Systems 10 (1992) 71-78:
what the toolkit knows of this one paper, kept apart from the generic derivation.

`paper` transcribes its printed equations, `errata` compares them with the derivation and judges
its claims, `figures` recomputes its Fig. 2, `scara` holds its robot and assumptions, `document`
writes its sections of the SCARA's LaTeX document and `plugin` plugs all of it into the pipeline
(derive.plugins). `check`, here, is what the description reader asks before anything is derived.
"""
from derive.model import LINK_FIELDS, PRISMATIC, REVOLUTE, ModelError, Robot

JOINTS = (REVOLUTE, REVOLUTE, PRISMATIC, REVOLUTE)
# The contract's parameter vector, as the paper's equations name it.
PARAM_NAMES = ("l1", "l2", "d2", "g") + tuple(f"{f}{i}" for i in range(1, 5) for f in LINK_FIELDS)

# The reference, as the title page and the bibliography print it (LaTeX).
AUTHORS = r"S.\,K.~Padhy"
TITLE = "On the dynamics of SCARA robot"
JOURNAL = "Robotics and Autonomous Systems"
VOLUME, YEAR, PAGES = "10", "1992", "71--78"
CITATION = rf"{AUTHORS}, {TITLE}, \emph{{{JOURNAL}}} {VOLUME} ({YEAR}) {PAGES}."


def check(robot: Robot, where: str) -> None:
    """The paper's results are about its 2R-P-R SCARA, in the symbols its equations use (l1, l2, d2,
    g, then m1, cx1, ..., Ia4): refuse any other chain or parameter vector."""
    joints = tuple(link.joint for link in robot.links)
    if joints != JOINTS or robot.parameter_names != PARAM_NAMES:
        raise ModelError(f"{where}: 'padhy1992' describes the paper's SCARA: joints R R P R and the parameters "
                         f"l1, l2, d2, g, m1, ..., Ia4; this robot has joints {' '.join(joints)} and "
                         f"{len(robot.parameters)} parameters")
