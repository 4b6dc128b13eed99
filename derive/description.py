"""Deprecated: kept for one release as a thin re-export. The TOML reader is derive.readers.toml,
its grammar derive.readers.grammar, the Description derive.ir."""
from derive.ir import Assumption, Description
from derive.readers.toml import ROBOTS, load, parse

__all__ = ["ROBOTS", "Assumption", "Description", "load", "parse"]
