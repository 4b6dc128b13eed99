"""Identifiers and reserved names: what a description may call things, what each output language
forbids (C's keywords and <math.h>, Python's keywords, builtins and the module's globals), the
generated code's own names, and how free text is made safe for a comment or docstring.

A leaf of the package: the readers ask it while they read (derive.readers), and each backend's
config points at its table (derive.backends.c, derive.backends.python), so that no reader imports
a printer. Every string from a description that reaches generated text goes through
`check_identifier` (names) or `c_comment` / `python_docstring` (free text), once.
"""
from __future__ import annotations

import builtins
import keyword
import re
from collections.abc import Iterable

from derive.model import ModelError

IDENTIFIER = re.compile(r"[A-Za-z][A-Za-z0-9_]*")  # the names a description may use (used with fullmatch)
ROBOT_NAME = re.compile(r"[a-z][a-z0-9_]*")  # a robot's name: its C prefix and its Python module
# characters of a robot name: it names files (c/NAME.c, ...) and prefixes every C identifier, so
# far below a file system's 255 bytes, with room for the longest suffix
MAX_ROBOT_NAME = 64

_C_KEYWORDS = frozenset("""
auto break case char const continue default do double else enum extern float for goto if inline int long
register restrict return short signed sizeof static struct switch typedef union unsigned void volatile while
_Bool _Complex _Imaginary bool true false asm fortran
""".split())
# <math.h> (C99): functions and macros. A local of one of these names shadows a function the
# generated code may call (sympy's printer can emit any of them); a macro's name is expanded or redefined.
_C_MATH = frozenset("""
acos asin atan atan2 cos sin tan acosh asinh atanh cosh sinh tanh exp exp2 expm1 frexp ilogb ldexp log log10
log1p log2 logb modf scalbn scalbln cbrt fabs hypot pow sqrt erf erfc lgamma tgamma ceil floor nearbyint rint
lrint llrint round lround llround trunc fmod remainder remquo copysign nan nextafter nexttoward fdim fmax fmin
fma fpclassify isfinite isinf isnan isnormal signbit isgreater isgreaterequal isless islessequal islessgreater
isunordered float_t double_t
NAN INFINITY HUGE_VAL HUGE_VALF HUGE_VALL FP_NAN FP_INFINITE FP_ZERO FP_SUBNORMAL FP_NORMAL FP_ILOGB0
FP_ILOGBNAN FP_FAST_FMA FP_FAST_FMAF FP_FAST_FMAL MATH_ERRNO MATH_ERREXCEPT math_errhandling
M_E M_LOG2E M_LOG10E M_LN2 M_LN10 M_PI M_PI_2 M_PI_4 M_1_PI M_2_PI M_2_SQRTPI M_SQRT2 M_SQRT1_2
NULL EOF errno assert main
""".split())
# the f variants (cosf, sqrtf, ...) of every function above, used by the single-precision code
C_RESERVED = _C_KEYWORDS | _C_MATH | {name + "f" for name in _C_MATH if name.islower()} \
    | {name + "l" for name in _C_MATH if name.islower()}

# the generated module's own imports and globals (a local of one of these names would shadow it)
PYTHON_MODULE_NAMES = frozenset({
    "math", "operator", "Mapping", "numpy", "collections", "PARAM_NAMES", "NQ", "NV", "NF", "FRAME_NAMES", "NB", "NG",
    "CHUNK", "REACH_TOLERANCE",
    "PIVOT_TOLERANCE", "check_parameters", "forward_dynamics", "inverse_kinematics",
})
PYTHON_RESERVED = frozenset(keyword.kwlist) | frozenset(keyword.softkwlist) | frozenset(dir(builtins)) \
    | PYTHON_MODULE_NAMES


RESERVED = {"C": C_RESERVED, "Python": PYTHON_RESERVED}  # LaTeX has none: names reach it through its printer


def check_name(name: str, where: str, language: str, reserved: frozenset) -> None:
    """Refuse a name that is not an identifier of the description grammar or is reserved in `language`."""
    if not isinstance(name, str) or not IDENTIFIER.fullmatch(name):
        raise ModelError(f"{where}: {name!r} is not a valid name (a letter, then letters, digits or _)")
    if name in reserved:
        raise ModelError(f"{where}: {name!r} is reserved in the generated {language}; choose another name")


# Names the generated code uses for its own arrays and locals (both backends): a parameter or an
# argument may not take them. Names of this pattern are made by the derivation itself.
GENERATED_NAMES = frozenset({"q", "qd", "qdd", "tau", "p", "P", "M", "T", "J", "h", "out", "batch", "beta", "pi",
                             "g_", "pose", "elbow", "s_elbow", "r2", "outside", "C2_num", "C2_den"})
GENERATED_PATTERN = re.compile(r"q\d+(_d|_dd)?|[CS]\d+|beta\d+|_.*|tau_g|M[XYZ]\d+|(XX|XY|XZ|YY|YZ|ZZ)\d+")


def check_identifier(name: str, where: str, prefix: str = "") -> None:
    """A name valid in every backend and free of the generated code's own names (it becomes a C
    local, a C macro's suffix and a Python local); `prefix` is the robot's, whose functions it must
    not shadow."""
    for language, reserved in RESERVED.items():
        check_name(name, where, language, reserved)
    if name in GENERATED_NAMES or GENERATED_PATTERN.fullmatch(name) or prefix and name.startswith(prefix + "_"):
        raise ModelError(f"{where}: {name!r} is reserved for the generated code; choose another name")


# the macros every generated header defines as <PREFIX>_<suffix>
C_MACRO_SUFFIXES = ("H", "PI", "PIVOT_TOLERANCE", "REACH_TOLERANCE", "NQ", "NV", "NF", "NP", "NB", "NG", "OK", "UNREACHABLE",
                    "SINGULAR", "INVALID_INPUT", "NON_PHYSICAL")


def check_robot_name_length(name: str, where: str) -> None:
    """Refuse a robot name longer than MAX_ROBOT_NAME while reading, rather than at write time with
    the file system's "File name too long"."""
    if len(name) > MAX_ROBOT_NAME:
        raise ModelError(f"{where}: the robot name has {len(name)} characters; at most {MAX_ROBOT_NAME} (it names "
                         f"the generated files and prefixes every C identifier)")


def check_robot_name(name: str, where: str) -> None:
    """A robot name (the C prefix, the Python module's name) whose macros and module are valid: `m`
    would define M_PI, `numpy` would be a module that imports itself."""
    check_name(name, where, "Python", PYTHON_RESERVED)
    check_name(name, where, "C", C_RESERVED)
    clash = [f"{name.upper()}_{s}" for s in C_MACRO_SUFFIXES if f"{name.upper()}_{s}" in C_RESERVED]
    if clash:
        raise ModelError(f"{where}: {name!r} would define {clash[0]}, reserved in C; choose another name")


def check_case_clashes(names: Iterable[str], where: str) -> None:
    """Refuse two names that differ only in case: C's macros upper-case them into one."""
    seen: dict[str, str] = {}
    for name in names:
        other = seen.setdefault(name.upper(), name)
        if other != name:
            raise ModelError(f"{where}: {other!r} and {name!r} differ only in case; the C macros "
                             f"<ROBOT>_P_{name.upper()} would be one name")


def printable(text: str) -> str:
    """Free text on one line of printable characters: control characters (newlines, tabs, NUL)
    become spaces, runs of spaces one."""
    return " ".join("".join(ch if ch.isprintable() else " " for ch in text).split())


def c_comment(text: str) -> str:
    """Free text safe inside a C block comment: `*/` cannot end it, `/*` cannot nest-warn, and no
    backslash-newline or trigraph can splice a line."""
    text = printable(text).replace("\\", "/").replace("??", "?\u200b?")
    return text.replace("*/", "* /").replace("/*", "/ *")


def python_docstring(text: str) -> str:
    """Free text safe inside a triple-quoted Python docstring: no backslash escape, no quote that
    could end it (a trailing quote would meet the closing three)."""
    return printable(text).replace("\\", "\\\\").replace('"', "'")
