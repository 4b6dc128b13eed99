"""Description files written from Python data and run through the whole pipeline, for the hardening
and fuzz tests: TOML text, the derived files, the C compiled with -Werror, the Python imported."""
import io
import json
import re
import shutil
import subprocess
import sys
import tokenize

from generated_code import import_module_from

from derive.app import generate

WERROR = ("-std=c99", "-O2", "-Wall", "-Wextra", "-Werror", "-pedantic")


def toml_value(value) -> str:
    """A Python value as TOML (strings as JSON strings, which TOML reads alike)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float, str)):
        return json.dumps(value)
    if isinstance(value, list):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{json.dumps(str(k))} = {toml_value(v)}" for k, v in value.items()) + " }"
    raise TypeError(type(value))


def toml(data: dict) -> str:
    """TOML text of a description: top-level keys, [[links]] and [assumptions.<key>] tables."""
    lines = []
    for key, value in data.items():
        if key not in ("links", "assumptions") or not isinstance(value, (list, dict)) or key == "links" and not all(
                isinstance(r, dict) for r in value) or key == "assumptions" and not (isinstance(value, dict) and all(
                isinstance(t, dict) for t in value.values())):
            lines.append(f"{json.dumps(key)} = {toml_value(value)}")
    for row in data.get("links", []) if isinstance(data.get("links"), list) else []:
        if isinstance(row, dict):
            lines.append("[[links]]")
            lines += [f"{json.dumps(k)} = {toml_value(v)}" for k, v in row.items()]
    tables = data.get("assumptions")
    if isinstance(tables, dict) and all(isinstance(t, dict) for t in tables.values()):
        for name, table in tables.items():
            lines.append(f"[assumptions.{json.dumps(name)}]")
            lines += [f"{json.dumps(k)} = {toml_value(v)}" for k, v in table.items()]
    return "\n".join(lines) + "\n"


def write(tmp_path, data: dict, name="robot.toml"):
    """The description written to tmp_path/name; its path."""
    path = tmp_path / name
    path.write_text(toml(data))
    return path


def derive(path) -> dict:
    """Every generated file of one description ({relative path: text or bytes})."""
    files, _ = generate([path], verbose=False)
    return files


def derive_counted(path) -> tuple:
    """(every generated file, the operation count of each generated function) of one description."""
    files, stages = generate([path], verbose=False)
    return files, stages.counts


def compile_c(tmp_path, files, robot, compiler="gcc"):
    """The robot's generated C compiled warning-free (-Werror) as a shared library; its path."""
    directory = tmp_path / "c"
    directory.mkdir(exist_ok=True)
    for rel in (f"c/{robot}.c", f"c/{robot}.h"):
        (directory / rel[2:]).write_text(files[rel])
    lib = directory / f"lib{robot}_{compiler}.so"
    subprocess.run([shutil.which(compiler), *WERROR, "-shared", "-fPIC", "-o", str(lib), str(directory / f"{robot}.c"),
                    "-lm"], check=True, capture_output=True, text=True)
    return lib


def import_python(tmp_path, files, robot, module_name=None):
    """The robot's generated Python module, imported from its file."""
    path = tmp_path / f"{robot}.py"
    path.write_text(files[f"python/{robot}.py"])
    name = module_name or f"{robot}_hardening"
    module = import_module_from(path, name)
    sys.modules.pop(name, None)
    return module


def python_code_tokens(source: str) -> str:
    """The Python source with strings and comments removed: only what executes."""
    kept = [t.string for t in tokenize.generate_tokens(io.StringIO(source).readline)
            if t.type not in (tokenize.STRING, tokenize.COMMENT)
            and not (sys.version_info >= (3, 12) and t.type in (tokenize.FSTRING_START, tokenize.FSTRING_MIDDLE,
                                                                  tokenize.FSTRING_END))]
    return " ".join(kept)


def c_code(source: str) -> str:
    """The C source with comments removed (block comments end at the first */, as in C)."""
    return re.sub(r"//[^\n]*", " ", re.sub(r"/\*.*?\*/", " ", source, flags=re.S))
