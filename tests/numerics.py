"""The error measure the numeric comparisons share."""
import numpy as np

FLOOR = 1e-9  # absolute floor of the relative error's denominator


def rel_err(actual, expected, floor: float = FLOOR) -> float:
    """||actual - expected|| / max(||expected||, floor) (Frobenius norm for matrices): relative, and
    absolute below `floor` so that an expected zero does not divide by zero."""
    actual, expected = np.asarray(actual, float), np.asarray(expected, float)
    return float(np.linalg.norm(actual - expected)) / max(float(np.linalg.norm(expected)), floor)
