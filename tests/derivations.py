"""Derivations shared by the tests of one run: a description file derived by `derive_all` once per run,
not once per test module or per xdist worker.

The key is what the derivation reads: the description's bytes and file name (the robot's name and the
document's source line come from it), whether it is a shipped robot, the URDF options, and a hash of the
derive package's and templates' source. Results live in memory and, for the other workers of the same
run, pickled under the run's base temporary folder behind a file lock; a new run starts with an empty
folder, so nothing outlives the run, and a source edit between two derivations would change the key.
The freshness tests of generated/ (test_derive_cli) do not use this: they derive in a subprocess.
"""
from __future__ import annotations

import hashlib
import json
import pickle
from functools import cache
from pathlib import Path

from filelock import FileLock
from paths import ROOT

from derive.app import Stages, derive_all
from derive.output import Run
from derive.readers.toml import ROBOTS

SOURCES = (ROOT / "derive", ROOT / "templates")


@cache
def source_hash() -> str:
    """SHA-256 over the relative path and bytes of every file of the derive package and the templates."""
    digest = hashlib.sha256()
    for folder in SOURCES:
        for path in sorted(p for p in folder.rglob("*") if p.is_file() and "__pycache__" not in p.parts):
            digest.update(path.relative_to(ROOT).as_posix().encode() + b"\0" + path.read_bytes() + b"\0")
    return digest.hexdigest()


class Derivations:
    """derive_all([path], urdf=...) by key, computed once per run; `folder` is shared by the run's workers."""

    def __init__(self, folder: Path):
        self.folder = folder
        self.folder.mkdir(parents=True, exist_ok=True)
        self.memory: dict[str, tuple[Run, Stages]] = {}

    def key(self, path: Path, urdf: dict | None) -> str:
        path = Path(path)
        shipped = path.resolve().parent == ROBOTS.resolve()
        options = {k: v for k, v in (urdf or {}).items() if v}  # lock=[] is no lock, as read_description reads it
        head = json.dumps([path.name, shipped, options, source_hash()], sort_keys=True).encode()
        return hashlib.sha256(head + b"\0" + path.read_bytes()).hexdigest()

    def derive(self, path: Path, urdf: dict | None = None) -> tuple[Run, Stages]:
        """(Run, Stages) of derive_all([path], verbose=False, urdf=urdf), derived at most once per run."""
        key = self.key(path, urdf)
        if key not in self.memory:
            stored = self.folder / f"{key}.pickle"
            with FileLock(str(self.folder / f"{key}.lock")):
                if stored.is_file():
                    result = pickle.loads(stored.read_bytes())
                else:
                    result = derive_all([path], verbose=False, urdf=urdf)
                    stored.write_bytes(pickle.dumps(result))
            self.memory[key] = result
        return self.memory[key]

    def files(self, path: Path, urdf: dict | None = None) -> dict:
        """Every generated file of the description ({relative path: text or bytes}), as `generate` gives."""
        return self.derive(path, urdf)[0].files


def write_outputs(files: dict, folder: Path) -> Path:
    """Write one robot's generated files ({relative path: text}, as `Run.outputs[name]`) under
    `folder`, making its subfolders; returns folder."""
    for rel, content in files.items():
        (folder / rel).parent.mkdir(parents=True, exist_ok=True)
        (folder / rel).write_text(content)
    return folder
