"""The readers: each turns a robot file into the same `derive.ir.Description` (a TOML description,
derive.readers.toml with its bounded expression grammar in derive.readers.grammar; a URDF,
derive.readers.urdf). `read` dispatches by the file's suffix."""
from __future__ import annotations

from pathlib import Path

from derive.ir import Description
from derive.model import ModelError
from derive.readers.toml import ROBOTS, load
from derive.readers.urdf import load_urdf

__all__ = ["ROBOTS", "load", "load_urdf", "read"]


def read(path, urdf: dict | None = None) -> Description:
    """A robot description file: TOML or, by its suffix, URDF, which takes the options `urdf`
    ({name, base, tip, lock}, see derive.readers.urdf.load_urdf); they are an error on a TOML file."""
    if Path(path).suffix.lower() == ".urdf":
        return load_urdf(path, **(urdf or {}))
    given = sorted(k for k, v in (urdf or {}).items() if v)
    if given:
        raise ModelError(f"{path}: {', '.join('--' + k for k in given)} apply to URDF files only")
    return load(path)
