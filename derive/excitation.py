"""Deprecated: kept for one release as a thin re-export of derive.identification.excitation."""
from derive.identification.excitation import *  # noqa: F403
