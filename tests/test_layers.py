"""The package's layers, read from its imports (`make lint` runs this file): each module imports only
from its own layer or the layers below it, no module imports itself through a cycle, no import sits
inside a function (but the documented optional dependencies), and no private name is imported
from another module. The table is the README's "Layout"."""
import ast
from pathlib import Path

import pytest

DERIVE = Path(__file__).resolve().parent.parent / "derive"

# Bottom to top. A module belongs to the first prefix it starts with, the longest listed first.
LAYERS = (
    ("derive.model",),
    ("derive.naming", "derive.plugins"),
    ("derive.simplification",),
    ("derive.ir",),
    ("derive.identification",),
    ("derive.algorithms",),
    ("derive.lowering",),
    ("derive.backends",),
    ("derive.readers",),
    ("derive.output",),
    ("derive.padhy1992",),
    # the command line and the stages; the deprecated re-exports of the old paths
    ("derive.app", "derive.__main__", "derive.pipeline", "derive.description", "derive.excitation", "derive"),
)
# imports a function may make: optional dependencies, loaded only by the function that needs them
OPTIONAL = {"pinocchio", "cvxpy"}


def module_name(path: Path) -> str:
    parts = path.relative_to(DERIVE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def layer(module: str) -> int:
    matches = [(len(prefix), k) for k, prefixes in enumerate(LAYERS) for prefix in prefixes
               if module == prefix or module.startswith(prefix + ".")]
    assert matches, f"{module} is in no layer: add it to LAYERS (and the README's Layout)"
    return max(matches)[1]


def imports(path: Path) -> list:
    """(line, imported module, names, inside a function) of every import of derive in `path`."""
    tree = ast.parse(path.read_text())
    inside = {id(sub) for node in ast.walk(tree) if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef))
              for sub in ast.walk(node)}
    out: list = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module:
            names = [a.name for a in node.names]
            if node.module == "derive":  # from derive import app: the submodules
                out += [(node.lineno, f"derive.{n}", [], id(node) in inside) for n in names]
            else:
                out.append((node.lineno, node.module, names, id(node) in inside))
        elif isinstance(node, ast.Import):
            out += [(node.lineno, a.name, [], id(node) in inside) for a in node.names]
    return out


MODULES = {module_name(p): p for p in sorted(DERIVE.rglob("*.py"))}


@pytest.mark.parametrize("module", sorted(MODULES))
def test_a_module_imports_only_from_its_layer_and_below(module):
    own = layer(module)
    for line, target, _, _ in imports(MODULES[module]):
        if target.split(".")[0] != "derive":
            continue
        assert layer(target) <= own, f"{MODULES[module].name}:{line}: {module} imports {target}, a higher layer"


@pytest.mark.parametrize("module", sorted(MODULES))
def test_no_import_inside_a_function_but_optional_dependencies(module):
    for line, target, _, inside in imports(MODULES[module]):
        assert not inside or target.split(".")[0] in OPTIONAL, \
            f"{MODULES[module].name}:{line}: import of {target} inside a function"


@pytest.mark.parametrize("module", sorted(MODULES))
def test_no_private_name_is_imported_from_another_module(module):
    for line, target, names, _ in imports(MODULES[module]):
        private = [n for n in names if n.startswith("_") and n != "__all__"]
        assert not (target.startswith("derive") and private), f"{module}:{line}: imports {private} from {target}"


def graph() -> dict:
    """{module: the derive modules it imports}, a package's import read as its __init__'s."""
    edges = {}
    for module, path in MODULES.items():
        targets = set()
        for _, target, names, _ in imports(path):
            if target.split(".")[0] != "derive":
                continue
            # `from derive.x import y` imports the submodule derive.x.y when there is one
            targets |= {f"{target}.{n}" for n in names if f"{target}.{n}" in MODULES} or {target}
        edges[module] = {t for t in targets if t in MODULES and t != module}
    return edges


def cycles(edges: dict) -> list:
    """The strongly connected components of more than one module (Tarjan)."""
    index: dict = {}
    low: dict = {}
    stack: list = []
    on: set = set()
    found: list = []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(edges[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(edges):
        if v not in index:
            visit(v)
    return found


def test_no_import_cycle():
    edges = graph()
    # a package may import its own submodules (its __init__ re-exports them); a submodule that
    # imports its package's __init__ back is a cycle like any other
    assert cycles(edges) == []


def test_the_cycle_finder_finds_a_cycle():
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert cycles({"a": {"b"}, "b": set()}) == []


@pytest.mark.parametrize("reference", ["reference.py", "lagrange.py", "numerics.py", "robot_models.py", "urdf_robots.py"])
def test_the_independent_references_import_nothing_they_check(reference):
    # the numeric recursion, the Lagrange derivation and the Pinocchio models share no code with the
    # algorithms, the lowering or the backends (they may read the model and the readers' output)
    for line, target, _, _ in imports(Path(__file__).parent / reference):
        assert not target.startswith(("derive.algorithms", "derive.lowering", "derive.backends")), \
            f"{reference}:{line} imports {target}"
