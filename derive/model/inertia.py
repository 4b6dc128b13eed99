"""The one home of inertia algebra: the order of a tensor's entries, Khalil's standard parameters
of a link (M, MX, ..., IA), the parallel-axis shift and the change of frame of a body's inertial
parameters. Everything here is plain arithmetic on entries, so the same formula serves sympy
expressions (the derivation) and floats or numpy arrays (the readers and the identification).
"""
from __future__ import annotations

import numpy as np
import sympy as sp

# Inertia tensor entries of a link, about its centre of mass, in link-frame axes.
INERTIA_FIELDS = ("Ixx", "Ixy", "Ixz", "Iyy", "Iyz", "Izz")
# (row, column) of each of INERTIA_FIELDS in the 3x3 tensor
INERTIA_ENTRIES = ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2))

# Khalil's standard parameters of a link, in the order of the standard parameter vector: mass, first
# moments m c, the inertia about the joint frame's origin, viscous and Coulomb friction, armature.
STANDARD_FIELDS = ("M", "MX", "MY", "MZ", "XX", "XY", "XZ", "YY", "YZ", "ZZ", "FV", "FC", "IA")
NSL = len(STANDARD_FIELDS)  # standard parameters per link


def standard_names(nq: int) -> tuple:
    """The names of the standard parameters of an nq-joint chain: M1, MX1, ..., IA1, M2, ..."""
    return tuple(f"{f}{i}" for i in range(1, nq + 1) for f in STANDARD_FIELDS)


def _outer(u, v):
    return u * v.T if isinstance(u, sp.MatrixBase) else np.outer(u, v)


def _dot(u, v):
    return (u.T * v)[0] if isinstance(u, sp.MatrixBase) else u @ v


def _eye(like):
    return sp.eye(3) if isinstance(like, sp.MatrixBase) else np.eye(3)


def shifted_inertia(inertia, h, m, r):
    """A body's inertia about a new origin, the old one at r from it (parallel axes, with the first
    moment h about the old origin): I + m (|r|^2 1 - r r^T) + 2 (r.h) 1 - r h^T - h r^T. With the
    old origin at the centre of mass (h = 0) this is Steiner's I_o = I_c + m (|c|^2 1 - c c^T); with
    mass -m it goes back. sympy matrices (3x1 columns) or numpy arrays alike."""
    one = _eye(r)
    return inertia + m * (_dot(r, r) * one - _outer(r, r)) + 2 * _dot(r, h) * one - _outer(r, h) - _outer(h, r)


def about_origin(inertia, m, c):
    """The inertia about a frame's origin of a body with inertia `inertia` about its centre of mass
    c (Steiner; `shifted_inertia` with no first moment)."""
    return shifted_inertia(inertia, c * 0, m, c)


def moved_inertia(m, h, inertia, rotation, translation) -> tuple:
    """(h', I') of a body given in frame F by its mass m, first moment h and inertia about F's
    origin, in a frame J where x_J = E x_F + t (E `rotation`, t `translation`): h' = E h + m t and
    I' = E I E^T shifted to J's origin (`shifted_inertia`, with the rotated first moment)."""
    u = rotation @ h
    return u + m * translation, shifted_inertia(rotation @ inertia @ rotation.T, u, m, translation)


def tensor(entries):
    """The symmetric 3x3 tensor of six entries in INERTIA_FIELDS order (a sympy Matrix for sympy
    entries, else a numpy array)."""
    rows = [[entries[INERTIA_ENTRIES.index((min(a, b), max(a, b)))] for b in range(3)] for a in range(3)]
    if any(isinstance(e, sp.Basic) for e in entries):
        return sp.Matrix(rows)
    return np.array(rows, dtype=float)


def entries(matrix) -> tuple:
    """The six entries of a symmetric 3x3 tensor, in INERTIA_FIELDS order."""
    return tuple(matrix[r, c] for r, c in INERTIA_ENTRIES)
