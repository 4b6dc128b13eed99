"""The SCARA of Padhy (1992), exactly as in `shared/contract/scara.md`.

Standard DH, q = (theta1, theta2, d3, theta4), with d_3 = -q3 so that d3 > 0 lowers the tool.
"""
import sympy as sp

from derive.model import LINK_FIELDS, Robot, link_symbols, symbolic_link

l1, l2, d2, g = sp.symbols("l1 l2 d2 g", real=True)
# Only the paper's assumptions use the length of link 3 (it places link 3's centre of mass).
l3 = sp.Symbol("l3", real=True)
q1, q2, q3, q4 = sp.symbols("q1 q2 q3 q4", real=True)

GEOMETRY = (l1, l2, d2, g)
PARAMETERS = GEOMETRY + tuple(link_symbols(i)[f] for i in range(1, 5) for f in LINK_FIELDS)
PARAM_NAMES = tuple(p.name for p in PARAMETERS)


def scara() -> Robot:
    """The paper's 2R-P-R SCARA with the contract's 56 symbolic parameters."""
    links = (
        symbolic_link(1, "R", q1, theta=q1, d=0, a=l1, alpha=0),
        symbolic_link(2, "R", q2, theta=q2, d=-d2, a=l2, alpha=0),
        symbolic_link(3, "P", q3, theta=0, d=-q3, a=0, alpha=0),
        symbolic_link(4, "R", q4, theta=q4, d=0, a=0, alpha=0),
    )
    return Robot(name="scara", links=links, gravity=(0, 0, -g), parameters=PARAMETERS)


def paper_assumptions() -> dict:
    """The paper's assumptions as a substitution {parameter symbol: value} (contract, section
    "The paper's assumptions"): thin rods for links 1 and 2, point masses for links 3 and 4,
    no friction and no armature. Lengths, d2, g and the four masses stay symbolic."""
    s = {i: link_symbols(i) for i in range(1, 5)}
    com = {1: (-l1 / 2, 0, 0), 2: (-l2 / 2, 0, d2), 3: (0, 0, l3 / 2), 4: (0, 0, 0)}
    rod = {1: l1, 2: l2}
    subs = {}
    for i in range(1, 5):
        for axis, value in zip(("cx", "cy", "cz"), com[i]):
            subs[s[i][axis]] = sp.sympify(value)
        izz = s[i]["m"] * rod[i] ** 2 / 12 if i in rod else sp.S.Zero
        for field in ("Ixx", "Ixy", "Ixz", "Iyz", "fv", "fc", "Ia"):
            subs[s[i][field]] = sp.S.Zero
        subs[s[i]["Iyy"]] = izz
        subs[s[i]["Izz"]] = izz
    return subs


# Arguments of the generated paper_params(l1, l2, l3, d2, m1, m2, m3, m4, g=9.81), in the contract's order.
PAPER_ARGUMENTS = (l1, l2, l3, d2) + tuple(link_symbols(i)["m"] for i in range(1, 5)) + (g,)
