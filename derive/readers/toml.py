"""Robot description files (TOML): parsed and validated here, turned into a `derive.model.Robot`.

Nothing from a file reaches `eval`, `exec` or `sympify`: values are TOML numbers, or strings read
by the small arithmetic grammar below (numbers, parameter names, `q`, `pi`, + - * / ^ and
parentheses), numbers becoming exact rationals, within the limits below (MAX_EXPRESSION, MAX_DEPTH,
MAX_EXPONENT, MAX_TERMS, MAX_MAGNITUDE). Names are checked against every backend's reserved words
(derive.naming). Every error, whatever the TOML holds, is a `ModelError` naming the file, the
link and the field.

A file (see derive/robots/*.toml and README.md):

    name = "planar2r"                 # prefix of the generated code: planar2r_inverse_dynamics, ...
    title = "Planar 2R arm"           # optional, for the document
    convention = "standard"           # or "modified" (Craig, Khalil): alpha and a of row i act before joint i
    parameters = ["l1", "l2", "g"]    # constant parameters, first in the parameter vector
    gravity = [0, "-g", 0]            # base frame
    friction = true                   # per-joint fv, fc parameters (default true)
    armature = true                   # per-joint Ia parameters (default true)

    [[links]]                         # one per joint, base to tool
    joint = "R"                       # "R" or "P"
    theta = "q"                       # the joint variable `q` goes in its slot: "q", "-q", "q - pi/2"
    d = 0
    a = "l1"
    alpha = 0
    # optional: m, com = [x, y, z], inertia = [[..3x3..]] or [Ixx, Ixy, Ixz, Iyy, Iyz, Izz],
    # fv, fc, Ia; each a number or an expression. An omitted field becomes the parameter m1, cx1,
    # ..., Ia1 of the contract; a bare new name becomes a parameter too, in order of appearance.
    # parent = 1                      # optional (a kinematic tree): the link, 1-based, whose DH frame
    #                                 # this row starts from; 0 the base. Default: the previous link.

A file where any link has `parent` is a kinematic tree (derive.algorithms.tree; standard DH only):
every parent comes before its children, and the links are listed depth first (a link's subtree
right after it, the order in which Pinocchio numbers the joints), so joint i is link i of the file.

    [assumptions.paper]               # optional: generates <name>_params(...) -> parameter dict
    doc = "What this parameter set is."
    arguments = ["l1", "l2", "m1", "m2", "g"]
    defaults = { g = 9.81 }
    values = { cx1 = "-l1/2", Izz1 = "m1*l1^2/12" }   # parameters not listed keep their argument or 0
"""
from __future__ import annotations

import dataclasses
import difflib
import hashlib
import re
import tomllib
from pathlib import Path

import sympy as sp

from derive import naming, plugins
from derive.ir import Assumption, Description
from derive.model import INERTIA_FIELDS, LINK_FIELDS, PRISMATIC, REVOLUTE, Link, ModelError, Robot
from derive.model.frames import dh_transform, rot_x_angle
from derive.model.inertia import INERTIA_ENTRIES
from derive.readers.grammar import Parser, check_magnitude, exact

ROBOTS = Path(__file__).resolve().parent.parent / "robots"
_LINK_NAME = re.compile(r"(?:" + "|".join(LINK_FIELDS) + r")([1-9][0-9]*)")

# Limits: a description is input from anyone, and no valid one may make the reader or the derivation
# hang. Each is far beyond what a robot needs; a value past one gets a ModelError naming it.
MAX_FILE_BYTES = 1 << 20       # a description file
MAX_LINKS = 32                 # joints (the customized recursion grows linearly with them)
MAX_NAMES = 64                 # declared parameters, assumption arguments, assumptions
MAX_TEXT = 2000                # characters of a title or a doc string
_TOP = {"name", "title", "convention", "parameters", "gravity", "friction", "armature", "links", "assumptions",
        "inverse_kinematics", "paper"}
_LINK = {"joint", "theta", "d", "a", "alpha", "m", "com", "inertia", "fv", "fc", "Ia", "parent"}


# ---------------------------------------------------------------------------- loading

class _Names:
    """The parameter vector as it is discovered: declared names first, then new names in order.

    When the file declares `parameters`, a name in an expression must be declared or one of the
    per-link names (m1, cx1, ..., Ia<n>): anything else is a typo, reported with the closest name."""

    def __init__(self, declared, where, n_links, prefix):
        self.symbols, self.n_links, self.prefix = [], n_links, prefix
        self.closed = declared is not None
        declared = _list(declared, f"{where}: parameters", str) if declared is not None else []
        if len(declared) > MAX_NAMES:
            raise ModelError(f"{where}: parameters: more than {MAX_NAMES} names")
        for name in declared:
            self.declare(name, f"{where}: parameters")
        self.declared = tuple(declared)

    def declare(self, name, where):
        naming.check_identifier(name, where, self.prefix)
        if any(s.name == name for s in self.symbols):
            raise ModelError(f"{where}: parameter {name!r} is declared twice")
        symbol = sp.Symbol(name, real=True)
        self.symbols.append(symbol)
        return symbol

    def __call__(self, name, where):
        for s in self.symbols:
            if s.name == name:
                return s
        if self.closed and not self.per_link(name):
            candidates = list(self.declared) + [s.name for s in self.symbols]
            close = difflib.get_close_matches(name, candidates, n=1)
            hint = f"; did you mean {close[0]!r}?" if close else f" (declared: {', '.join(self.declared) or 'none'})"
            raise ModelError(f"{where}: unknown parameter {name!r}{hint}")
        return self.declare(name, where)

    def per_link(self, name) -> bool:
        """Whether `name` is a per-link parameter of one of the links (m1, cx1, ..., Ia<n>)."""
        m = _LINK_NAME.fullmatch(name)
        return m is not None and int(m.group(1)) <= self.n_links


def _list(raw, where, kind=None, size=None) -> list:
    # a TOML array (of `kind` entries, of `size` entries), or a ModelError saying what it is instead
    if not isinstance(raw, list) or size is not None and len(raw) != size:
        length = f"{size} entries" if size is not None else "entries"
        raise ModelError(f"{where}: must be a list of {length}, got {raw!r}"[:300])
    if kind is not None:
        for k, v in enumerate(raw):
            if not isinstance(v, kind):
                raise ModelError(f"{where}[{k}]: must be a {kind.__name__}, got {type(v).__name__} {v!r}"[:300])
    return raw


def _table(raw, where) -> dict:
    if not isinstance(raw, dict):
        raise ModelError(f"{where}: must be a table, got {type(raw).__name__} {raw!r}"[:300])
    return raw


def _text(raw, where) -> str:
    if not isinstance(raw, str):
        raise ModelError(f"{where}: must be a string, got {type(raw).__name__} {raw!r}"[:300])
    if len(raw) > MAX_TEXT:
        raise ModelError(f"{where}: longer than {MAX_TEXT} characters")
    return raw


def _value(raw, where, names, joint_variable=None):
    if isinstance(raw, bool) or raw is None:
        raise ModelError(f"{where}: expected a number or an expression, got {raw!r}")
    if isinstance(raw, (int, float)):
        if isinstance(raw, float) and (raw != raw or raw in (float("inf"), float("-inf"))):
            raise ModelError(f"{where}: not a finite number ({raw})")
        value = exact(repr(raw) if isinstance(raw, float) else raw)
        check_magnitude(value, where, str(raw)[:40])
        return value
    if isinstance(raw, str):
        return Parser(raw, where, names, joint_variable).parse()
    raise ModelError(f"{where}: expected a number or an expression, got {type(raw).__name__}")


def load(path: str | Path) -> Description:
    """Read a robot description file; raises ModelError naming the file, link and field at fault."""
    path = Path(path)
    try:
        if path.stat().st_size > MAX_FILE_BYTES:
            raise ModelError(f"{path}: larger than {MAX_FILE_BYTES} bytes")
        raw = path.read_bytes()
        data = tomllib.loads(raw.decode("utf-8"))
    except (OSError, ValueError, RecursionError) as err:  # TOMLDecodeError and UnicodeDecodeError are ValueErrors
        if isinstance(err, ModelError):
            raise
        raise ModelError(f"{path}: {type(err).__name__ if isinstance(err, RecursionError) else err}") from None
    return dataclasses.replace(parse(data, str(path)), sha256=hashlib.sha256(raw).hexdigest())


def parse(data: dict, source: str = "<description>") -> Description:
    """Build the Description of already-parsed TOML data (see `load`)."""
    where = source
    _table(data, where)
    unknown = sorted(map(str, set(data) - _TOP))
    if unknown:
        raise ModelError(f"{where}: unknown key(s) {', '.join(unknown)} (known: {', '.join(sorted(_TOP))})")
    name = data.get("name")
    if not isinstance(name, str) or not naming.ROBOT_NAME.fullmatch(name):
        raise ModelError(f"{where}: name must be a lower-case identifier (the generated code's prefix), got {name!r}")
    naming.check_robot_name_length(name, f"{where}: name")
    naming.check_robot_name(name, f"{where}: name")
    convention = data.get("convention", "standard")
    if convention not in ("standard", "modified"):
        raise ModelError(f"{where}: convention must be 'standard' or 'modified', got {convention!r}")
    rows = data.get("links")
    if not isinstance(rows, list) or not rows:
        raise ModelError(f"{where}: at least one [[links]] table is needed")
    if len(rows) > MAX_LINKS:
        raise ModelError(f"{where}: {len(rows)} links; at most {MAX_LINKS} are supported")
    names = _Names(data.get("parameters"), where, len(rows), name)
    options = {k: data.get(k, True) for k in ("friction", "armature")}
    for k, v in options.items():
        if not isinstance(v, bool):
            raise ModelError(f"{where}: {k} must be true or false, got {v!r}")
    links = [_link(i, row, f"{where}: link {i}", names, options) for i, row in enumerate(rows, start=1)]
    gravity = data.get("gravity")
    if not isinstance(gravity, list) or len(gravity) != 3:
        raise ModelError(f"{where}: gravity must be a list of 3 entries (base frame), got {gravity!r}"[:300])
    gravity = tuple(_value(g, f"{where}: gravity[{k}]", names) for k, g in enumerate(gravity))
    naming.check_case_clashes([s.name for s in names.symbols], f"{where}: parameters")
    base = sp.ImmutableMatrix(sp.eye(4))
    parents = tree_parents(rows, where)
    if parents and convention == "modified":
        raise ModelError(f"{where}: link {next(i for i, row in enumerate(rows, 1) if 'parent' in row)}.parent: a tree "
                         "takes standard DH rows (convention = \"standard\"); a modified row's a and alpha belong to "
                         "its one child")
    if convention == "modified":
        base, links = _modified_to_standard(links, rows)
    try:
        robot = Robot(name=name, links=tuple(links), gravity=gravity, parameters=tuple(names.symbols), base=base,
                      parents=parents)
    except ModelError as err:  # the model's checks name the link and field; the file is added here
        raise ModelError(f"{where}: {err}") from None
    tables = _table(data.get("assumptions", {}), f"{where}: assumptions")
    if len(tables) > MAX_NAMES:
        raise ModelError(f"{where}: assumptions: more than {MAX_NAMES} sets")
    assumptions = tuple(_assumption(k, v, f"{where}: assumptions.{_shown(k)}", robot) for k, v in sorted(tables.items()))
    title = _text(data.get("title", name), f"{where}: title")
    ik, free = _inverse_kinematics(data.get("inverse_kinematics"), robot, f"{where}: inverse_kinematics")
    paper = _paper(data.get("paper"), robot, f"{where}: paper")
    return Description(robot, title, convention, assumptions, ik, paper, source, free_joint=free)


def tree_parents(rows: list, where: str) -> tuple:
    """Robot.parents (0-based, -1 the base) of the links' `parent` fields (1-based, 0 the base; the
    previous link where omitted), () when no link has one (a serial chain). A ModelError names the
    file, the link and the field of an unknown parent, a cycle, a parent listed after its child, or
    a link out of depth-first order."""
    if not any(isinstance(row, dict) and "parent" in row for row in rows):
        return ()
    n = len(rows)
    raw = []
    for i, row in enumerate(rows, start=1):
        value = row.get("parent", i - 1)
        if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value <= n:
            raise ModelError(f"{where}: link {i}.parent: unknown parent {value!r} (a link 1 to {n}, or 0 for the base)"
                             [:300])
        raw.append(value)
    for i in range(1, n + 1):
        _check_no_cycle(raw, i, where)
    for i, parent in enumerate(raw, start=1):
        if parent >= i:
            raise ModelError(f"{where}: link {i}.parent: link {parent} comes after its child link {i}; list every "
                             "parent before its children")
    path: list = []  # the links from the base to the previous one: where a depth-first order may go on
    for i, parent in enumerate(raw, start=1):
        while path and path[-1] != parent:
            path.pop()
        if parent and not path:
            raise ModelError(f"{where}: link {i}.parent: link {parent}'s subtree ended before link {i}; list the links "
                             "depth first (each link's subtree right after it, as Pinocchio numbers the joints)")
        path.append(i)
    return tuple(p - 1 for p in raw)


def _check_no_cycle(raw: list, start: int, where: str) -> None:
    # follow the parents from link `start` to the base; meeting a link twice is a cycle
    seen, link = [start], raw[start - 1]
    while link:
        if link in seen:
            loop = " -> ".join(map(str, [*seen[seen.index(link):], link]))
            raise ModelError(f"{where}: link {link}.parent: the parents form a cycle ({loop})")
        seen.append(link)
        link = raw[link - 1]


def _shown(key: str) -> str:
    # a table key as a message shows it: bare when it is a name, quoted (newlines escaped) otherwise
    return key if naming.IDENTIFIER.fullmatch(key) else repr(key)


def _inverse_kinematics(value, robot, where):
    # (family, free joint): only a registered family, and only for a robot it solves, derived here
    # (0.05 s for the SCARA) so that a robot without the family's structure is refused with the
    # file's name; or a table [inverse_kinematics] with `free`, whose family the axes decide
    if value is None:
        return None, None
    if isinstance(value, dict):
        return None, _free_table(value, robot, where)
    if not isinstance(value, str):
        raise ModelError(f"{where}: must be the name of an inverse-kinematics family (a string, one of "
                         f"{', '.join(sorted(plugins.INVERSE_KINEMATICS))}) or a table with `free`, got "
                         f"{type(value).__name__} {value!r}"[:300])
    if value not in plugins.INVERSE_KINEMATICS:
        raise ModelError(f"{where}: unknown solver {value!r} (known: {', '.join(sorted(plugins.INVERSE_KINEMATICS))})")
    try:
        plugins.inverse_kinematics(value).derive(robot)
    except ModelError as err:
        raise ModelError(f"{where}: {value!r} does not fit this robot: {err}") from None
    return value, None


def _free_table(table: dict, robot, where) -> int:
    # [inverse_kinematics] free = "q7" or 7: the free joint of a 7-joint arm (IKFast's approach)
    unknown = sorted(set(table) - {"free"})
    if unknown:
        raise ModelError(f"{where}: unknown field(s) {', '.join(map(_shown, unknown))} (known: free)"[:300])
    if "free" not in table:
        raise ModelError(f"{where}: the table needs `free`, the joint whose value the caller gives")
    return free_joint(table["free"], [q.name for q in robot.q], f"{where}.free", robot.n)


def free_joint(value, names: list, where: str, n: int) -> int:
    """The 1-based number of the free joint `value`: a number 1 to n or one of the joints' `names`;
    a ModelError naming `where` otherwise (or when the arm does not have 7 joints)."""
    if isinstance(value, bool) or not isinstance(value, (int, str)):
        raise ModelError(f"{where}: must be a joint's name or its number (1 to {n}), got {type(value).__name__} "
                         f"{value!r}"[:300])
    if isinstance(value, int) and not 1 <= value <= n:
        raise ModelError(f"{where}: joint {value} is not one of 1 to {n}")
    if isinstance(value, str) and value not in names:
        raise ModelError(f"{where}: unknown joint {value!r} (known: {', '.join(names)})"[:300])
    if n != 7:
        raise ModelError(f"{where}: a free joint is for 7-joint arms; this one has {n}")
    return value if isinstance(value, int) else names.index(value) + 1


def _paper(value, robot, where):
    # only a registered paper, and only for the robot it is about (its plug-in's check)
    if value is None:
        return None
    if not isinstance(value, str):
        raise ModelError(f"{where}: must be the name of a paper (a string, one of {', '.join(sorted(plugins.PAPERS))}), "
                         f"got {type(value).__name__} {value!r}"[:300])
    if value not in plugins.PAPERS:
        raise ModelError(f"{where}: unknown paper {value!r} (known: {', '.join(sorted(plugins.PAPERS))})")
    plugins.paper_check(value)(robot, where)
    return value


def _link(i, row, where, names, options) -> Link:
    if not isinstance(row, dict):
        raise ModelError(f"{where}: must be a table")
    unknown = sorted(set(row) - _LINK)
    if unknown:
        raise ModelError(f"{where}: unknown field(s) {', '.join(unknown)} (known: {', '.join(sorted(_LINK))})")
    joint = row.get("joint")
    if joint not in (REVOLUTE, PRISMATIC):
        raise ModelError(f"{where}.joint: unknown joint type {joint!r} (use 'R' or 'P')")
    q = sp.Symbol(f"q{i}", real=True)
    slot = "theta" if joint == REVOLUTE else "d"
    dh = {}
    for f in ("theta", "d", "a", "alpha"):
        if f not in row:
            raise ModelError(f"{where}.{f}: missing DH entry")
        dh[f] = _value(row[f], f"{where}.{f}", names, q if f == slot else None)
    defaults = {f: sp.Symbol(f"{f}{i}", real=True) for f in LINK_FIELDS}

    def field_value(f):
        if f in row:
            return _value(row[f], f"{where}.{f}", names)
        if f in ("fv", "fc") and not options["friction"] or f == "Ia" and not options["armature"]:
            return sp.S.Zero
        return names(defaults[f].name, f"{where}.{f}")

    m = field_value("m")
    com = _vector(row, "com", ("cx", "cy", "cz"), where, names, field_value)
    inertia = _inertia(row, where, names, field_value)
    return Link(joint=joint, q=q, **dh, m=m, com=com, inertia=inertia,
                fv=field_value("fv"), fc=field_value("fc"), Ia=field_value("Ia"))


def _vector(row, key, fields, where, names, field_value):
    if key not in row:
        return tuple(field_value(f) for f in fields)
    raw = row[key]
    if not isinstance(raw, list) or len(raw) != 3:
        raise ModelError(f"{where}.{key}: must be a list of 3 entries, got {raw!r}")
    return tuple(_value(v, f"{where}.{key}[{k}]", names) for k, v in enumerate(raw))


def _inertia(row, where, names, field_value):
    if "inertia" not in row:
        return tuple(field_value(f) for f in INERTIA_FIELDS)
    raw = row["inertia"]
    if isinstance(raw, list) and len(raw) == 3 and all(isinstance(r, list) and len(r) == 3 for r in raw):
        m = [[_value(v, f"{where}.inertia[{r}][{c}]", names) for c, v in enumerate(rr)] for r, rr in enumerate(raw)]
        for r, c in ((0, 1), (0, 2), (1, 2)):
            if sp.expand(m[r][c] - m[c][r]) != 0:
                raise ModelError(f"{where}.inertia: not symmetric ([{r}][{c}] = {m[r][c]} but [{c}][{r}] = {m[c][r]})")
        return (m[0][0], m[0][1], m[0][2], m[1][1], m[1][2], m[2][2])
    if isinstance(raw, list) and len(raw) == 6:
        return tuple(_value(v, f"{where}.inertia[{k}]", names) for k, v in enumerate(raw))
    raise ModelError(f"{where}.inertia: give a 3x3 matrix or [Ixx, Ixy, Ixz, Iyy, Iyz, Izz], got {raw!r}")


def _modified_to_standard(links, rows):
    """A modified-DH chain as a standard-DH one with the same links and joints.

    Modified: A_i = Rx(alpha_i) Tx(a_i) Rz(theta_i) Tz(d_i), with alpha_i, a_i those of row i.
    Grouping the product as Rx(alpha_1) Tx(a_1) [Rz(theta_1) Tz(d_1) Rx(alpha_2) Tx(a_2)] ... gives a
    constant base transform and standard rows (theta_i, d_i, a_{i+1}, alpha_{i+1}) (Rx and Tx
    commute), the last one (theta_n, d_n, 0, 0). Standard frame i is then modified frame i moved by
    Rx(alpha_{i+1}) Tx(a_{i+1}), so each link's centre of mass and inertia are re-expressed there.
    """
    base = sp.ImmutableMatrix(sp.simplify(dh_transform(0, 0, links[0].a, links[0].alpha)))
    out = []
    for i, link in enumerate(links):
        nxt_a, nxt_alpha = (links[i + 1].a, links[i + 1].alpha) if i + 1 < len(links) else (sp.S.Zero, sp.S.Zero)
        r = rot_x_angle(-nxt_alpha)  # from modified frame i to standard frame i
        com = r * sp.Matrix(link.com) - sp.Matrix([nxt_a, 0, 0])
        inertia = r * link.inertia_matrix * r.T
        out.append(Link(joint=link.joint, q=link.q, theta=link.theta, d=link.d, a=nxt_a, alpha=nxt_alpha, m=link.m,
                        com=tuple(sp.expand(c) for c in com),
                        inertia=tuple(sp.expand(inertia[a, b]) for a, b in INERTIA_ENTRIES),
                        fv=link.fv, fc=link.fc, Ia=link.Ia))
    return base, out


def _assumption(name, table, where, robot) -> Assumption:
    # the key becomes <robot>_<key>_params in C and <key>_params in Python
    naming.check_identifier(name, where, robot.name)
    naming.check_identifier(f"{name}_params", where, robot.name)
    table = _table(table, where)
    extra = sorted(map(str, set(table) - {"arguments", "defaults", "values", "doc"}))
    if extra:
        raise ModelError(f"{where}: unknown key(s) {', '.join(extra)} (known: arguments, defaults, doc, values)")
    known = {p.name: p for p in robot.parameters}
    arguments: list[sp.Symbol] = []
    raw_arguments = _list(table.get("arguments", []), f"{where}.arguments", str)
    if len(raw_arguments) > MAX_NAMES:
        raise ModelError(f"{where}.arguments: more than {MAX_NAMES} names")
    for k, a in enumerate(raw_arguments):
        naming.check_identifier(a, f"{where}.arguments[{k}]", robot.name)
        if a in (x.name for x in arguments):
            raise ModelError(f"{where}.arguments: {a!r} is listed twice")
        arguments.append(known.get(a, sp.Symbol(a, real=True)))  # a name of the assumption alone, like l3
    by_name = {a.name: a for a in arguments}

    def names(n, w):
        if n not in by_name:
            close = difflib.get_close_matches(n, list(by_name), n=1)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            raise ModelError(f"{w}: {n!r} is not an argument of this assumption{hint}")
        return by_name[n]

    values = {}
    for k, v in _table(table.get("values", {}), f"{where}.values").items():
        if k not in known:
            raise ModelError(f"{where}.values: {k!r} is not a parameter of the robot")
        values[known[k]] = _value(v, f"{where}.values.{k}", names)
    defaults = {}
    for k, v in _table(table.get("defaults", {}), f"{where}.defaults").items():
        if k not in by_name or isinstance(v, bool) or not isinstance(v, (int, float)):
            raise ModelError(f"{where}.defaults.{k}: must be an argument with a number")
        # the default is printed as a Python float literal: finite and in range like every number
        defaults[k] = float(_value(v, f"{where}.defaults.{k}", names))
    doc = _text(table.get("doc", f"The parameter set {name!r}."), f"{where}.doc")
    return Assumption(name, tuple(arguments), defaults, values, doc)
