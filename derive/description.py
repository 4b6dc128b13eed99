"""Robot description files (TOML): parsed and validated here, turned into a `derive.model.Robot`.

Nothing from a file reaches `eval`, `exec` or `sympify`: values are TOML numbers, or strings read
by the small arithmetic grammar below (numbers, parameter names, `q`, `pi`, + - * / ^ and
parentheses), numbers becoming exact rationals. Every error is a `ModelError` naming the file,
the link and the field.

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

    [assumptions.paper]               # optional: generates <name>_params(...) -> parameter dict
    doc = "What this parameter set is."
    arguments = ["l1", "l2", "m1", "m2", "g"]
    defaults = { g = 9.81 }
    values = { cx1 = "-l1/2", Izz1 = "m1*l1^2/12" }   # parameters not listed keep their argument or 0
"""
from __future__ import annotations

import keyword
import re
import tomllib
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path

import sympy as sp

from derive import plugins
from derive.model import INERTIA_FIELDS, LINK_FIELDS, PRISMATIC, REVOLUTE, Link, ModelError, Robot
from derive.kinematics import dh_transform

ROBOTS = Path(__file__).resolve().parent / "robots"
_NAME = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")
# Names the generated code uses for itself: a parameter may not take them.
_RESERVED = {"q", "qd", "qdd", "tau", "p", "P", "M", "T", "J", "h", "out", "batch", "beta", "numpy", "pi", "g_",
             "pose", "elbow", "s_elbow", "r2", "cos", "sin", "sqrt", "atan2", "remainder", "fmin", "fmax", "fabs",
             "isfinite", "main", "int", "double", "float", "const", "void", "return", "if", "else", "for", "while",
             "static", "auto", "char", "long", "short", "signed", "unsigned", "struct", "union", "enum", "sizeof",
             "typedef", "extern", "register", "volatile", "switch", "case", "default", "break", "continue", "goto",
             "do", "inline", "restrict"}
_GENERATED_NAME = re.compile(r"^(q\d+(_d|_dd)?|[CS]\d+|beta\d+|_.*|tau_g|M[XYZ]\d+|(XX|XY|XZ|YY|YZ|ZZ)\d+)$")
_TOP = {"name", "title", "convention", "parameters", "gravity", "friction", "armature", "links", "assumptions",
        "inverse_kinematics", "paper"}
_LINK = {"joint", "theta", "d", "a", "alpha", "m", "com", "inertia", "fv", "fc", "Ia"}


@dataclass(frozen=True)
class Assumption:
    """A named parameter set: `<robot>_<name>_params(arguments)` in the generated code."""

    name: str
    arguments: tuple
    defaults: dict
    values: dict
    doc: str = ""


@dataclass(frozen=True)
class Description:
    """A parsed robot file: the robot and the options that pick the derived extras."""

    robot: Robot
    title: str
    convention: str
    assumptions: tuple = ()
    inverse_kinematics: str | None = None
    paper: str | None = None
    source: str = ""


# ---------------------------------------------------------------------------- expressions

_TOKEN = re.compile(r"\s*(?:(\d+\.?\d*(?:[eE][-+]?\d+)?|\.\d+(?:[eE][-+]?\d+)?)|([A-Za-z_][A-Za-z0-9_]*)|(\*\*|[-+*/^()]))")


def _tokens(text: str, where: str) -> list:
    out, pos = [], 0
    text = text.rstrip()
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        if not m:
            raise ModelError(f"{where}: cannot read {text[pos:]!r} in {text!r}")
        number, name, op = m.groups()
        out.append(("num", number) if number else ("name", name) if name else ("op", "^" if op == "**" else op))
        pos = m.end()
    return out


class _Parser:
    """Recursive descent over + - * / ^ ( ) for one field value."""

    def __init__(self, text: str, where: str, names, joint_variable):
        self.tokens, self.k, self.where = _tokens(text, where), 0, where
        self.names, self.joint_variable, self.text = names, joint_variable, text

    def parse(self):
        if not self.tokens:
            raise ModelError(f"{self.where}: empty expression")
        value = self.sum()
        if self.k != len(self.tokens):
            raise ModelError(f"{self.where}: unexpected {self.tokens[self.k][1]!r} in {self.text!r}")
        return value

    def peek(self):
        return self.tokens[self.k] if self.k < len(self.tokens) else (None, None)

    def take(self):
        token = self.peek()
        self.k += 1
        return token

    def sum(self):
        value = self.product()
        while self.peek() in (("op", "+"), ("op", "-")):
            op = self.take()[1]
            value = value + self.product() if op == "+" else value - self.product()
        return value

    def product(self):
        value = self.unary()
        while self.peek() in (("op", "*"), ("op", "/")):
            op = self.take()[1]
            right = self.unary()
            if op == "/" and right == 0:
                raise ModelError(f"{self.where}: division by zero in {self.text!r}")
            value = value * right if op == "*" else value / right
        return value

    def unary(self):
        if self.peek() in (("op", "-"), ("op", "+")):
            return -self.unary() if self.take()[1] == "-" else self.unary()
        return self.power()

    def power(self):
        base = self.atom()
        if self.peek() == ("op", "^"):
            self.take()
            exponent = self.unary()
            if not exponent.is_Integer:
                raise ModelError(f"{self.where}: only integer powers are allowed in {self.text!r}")
            return base ** exponent
        return base

    def atom(self):
        kind, value = self.take()
        if kind == "num":
            return _exact(value)
        if kind == "name":
            return self.name(value)
        if value == "(":
            inner = self.sum()
            if self.take() != ("op", ")"):
                raise ModelError(f"{self.where}: missing ')' in {self.text!r}")
            return inner
        raise ModelError(f"{self.where}: unexpected {value!r} in {self.text!r}")

    def name(self, name: str):
        if name == "pi":
            return sp.pi
        if name == "q":
            if self.joint_variable is None:
                raise ModelError(f"{self.where}: the joint variable q may only appear in the joint's DH slot")
            return self.joint_variable
        return self.names(name, self.where)


def _exact(text) -> sp.Rational:
    fraction = Fraction(str(text))
    return sp.Rational(fraction.numerator, fraction.denominator)


# ---------------------------------------------------------------------------- loading

class _Names:
    """The parameter vector as it is discovered: declared names first, then new names in order."""

    def __init__(self, declared, where):
        self.symbols = []
        for name in declared:
            self.declare(name, f"{where}: parameters")

    def declare(self, name, where):
        if not isinstance(name, str) or not _NAME.match(name):
            raise ModelError(f"{where}: {name!r} is not a valid parameter name")
        if name in _RESERVED or keyword.iskeyword(name) or _GENERATED_NAME.match(name):
            raise ModelError(f"{where}: {name!r} is reserved for the generated code; choose another name")
        if any(s.name == name for s in self.symbols):
            raise ModelError(f"{where}: parameter {name!r} is declared twice")
        symbol = sp.Symbol(name, real=True)
        self.symbols.append(symbol)
        return symbol

    def __call__(self, name, where):
        for s in self.symbols:
            if s.name == name:
                return s
        return self.declare(name, where)


def _value(raw, where, names, joint_variable=None):
    if isinstance(raw, bool) or raw is None:
        raise ModelError(f"{where}: expected a number or an expression, got {raw!r}")
    if isinstance(raw, (int, float)):
        if isinstance(raw, float) and (raw != raw or raw in (float("inf"), float("-inf"))):
            raise ModelError(f"{where}: not a finite number ({raw})")
        return _exact(repr(raw) if isinstance(raw, float) else raw)
    if isinstance(raw, str):
        return _Parser(raw, where, names, joint_variable).parse()
    raise ModelError(f"{where}: expected a number or an expression, got {type(raw).__name__}")


def load(path) -> Description:
    """Read a robot description file; raises ModelError naming the file, link and field at fault."""
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text())
    except (OSError, tomllib.TOMLDecodeError) as err:
        raise ModelError(f"{path}: {err}") from None
    return parse(data, str(path))


def parse(data: dict, source: str = "<description>") -> Description:
    """Build the Description of already-parsed TOML data (see `load`)."""
    where = source
    unknown = sorted(set(data) - _TOP)
    if unknown:
        raise ModelError(f"{where}: unknown key(s) {', '.join(unknown)} (known: {', '.join(sorted(_TOP))})")
    name = data.get("name")
    if not isinstance(name, str) or not re.match(r"^[a-z][a-z0-9_]*$", name):
        raise ModelError(f"{where}: name must be a lower-case identifier (the generated code's prefix), got {name!r}")
    convention = data.get("convention", "standard")
    if convention not in ("standard", "modified"):
        raise ModelError(f"{where}: convention must be 'standard' or 'modified', got {convention!r}")
    names = _Names(data.get("parameters", []), where)
    rows = data.get("links")
    if not isinstance(rows, list) or not rows:
        raise ModelError(f"{where}: at least one [[links]] table is needed")
    options = {k: data.get(k, True) for k in ("friction", "armature")}
    for k, v in options.items():
        if not isinstance(v, bool):
            raise ModelError(f"{where}: {k} must be true or false, got {v!r}")
    links = [_link(i, row, f"{where}: link {i}", names, options) for i, row in enumerate(rows, start=1)]
    gravity = data.get("gravity")
    if not isinstance(gravity, list) or len(gravity) != 3:
        raise ModelError(f"{where}: gravity must be a list of 3 entries (base frame), got {gravity!r}")
    gravity = tuple(_value(g, f"{where}: gravity[{k}]", names) for k, g in enumerate(gravity))
    base = sp.ImmutableMatrix(sp.eye(4))
    if convention == "modified":
        base, links = _modified_to_standard(links, rows)
    robot = Robot(name=name, links=tuple(links), gravity=gravity, parameters=tuple(names.symbols), base=base)
    assumptions = tuple(_assumption(k, v, f"{where}: assumptions.{k}", robot)
                        for k, v in sorted(data.get("assumptions", {}).items()))
    return Description(robot, str(data.get("title", name)), convention, assumptions,
                       _registered(data, "inverse_kinematics", plugins.INVERSE_KINEMATICS, where),
                       _registered(data, "paper", plugins.PAPERS, where), source)


def _registered(data, key, registry, where):
    # a plug-in's name (derive.plugins), or None when the key is absent
    value = data.get(key)
    if value is not None and value not in registry:
        raise ModelError(f"{where}: {key} must be one of {', '.join(sorted(registry))}, got {value!r}")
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
        r = _rot_x(-nxt_alpha)  # from modified frame i to standard frame i
        com = r * sp.Matrix(link.com) - sp.Matrix([nxt_a, 0, 0])
        inertia = r * link.inertia_matrix * r.T
        out.append(Link(joint=link.joint, q=link.q, theta=link.theta, d=link.d, a=nxt_a, alpha=nxt_alpha, m=link.m,
                        com=tuple(sp.expand(c) for c in com),
                        inertia=tuple(sp.expand(inertia[a, b]) for a, b in ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2))),
                        fv=link.fv, fc=link.fc, Ia=link.Ia))
    return base, out


def _rot_x(angle) -> sp.Matrix:
    c, s = sp.cos(angle), sp.sin(angle)
    return sp.Matrix([[1, 0, 0], [0, c, -s], [0, s, c]])


def _assumption(name, table, where, robot) -> Assumption:
    if not isinstance(table, dict) or set(table) - {"arguments", "defaults", "values", "doc"}:
        raise ModelError(f"{where}: needs arguments, values and optional defaults and doc")
    known = {p.name: p for p in robot.parameters}
    arguments = []
    for a in table.get("arguments", []):
        if not isinstance(a, str) or not _NAME.match(a):
            raise ModelError(f"{where}.arguments: {a!r} is not a valid name")
        arguments.append(known.get(a, sp.Symbol(a, real=True)))  # a name of the assumption alone, like l3
    by_name = {a.name: a for a in arguments}

    def names(n, w):
        if n not in by_name:
            raise ModelError(f"{w}: {n!r} is not an argument of this assumption")
        return by_name[n]

    values = {}
    for k, v in table.get("values", {}).items():
        if k not in known:
            raise ModelError(f"{where}.values: {k!r} is not a parameter of the robot")
        values[known[k]] = _value(v, f"{where}.values.{k}", names)
    defaults = {}
    for k, v in table.get("defaults", {}).items():
        if k not in by_name or isinstance(v, bool) or not isinstance(v, (int, float)):
            raise ModelError(f"{where}.defaults: {k!r} must be an argument with a number")
        defaults[k] = v
    return Assumption(name, tuple(arguments), defaults, values, str(table.get("doc", f"The parameter set {name!r}.")))
