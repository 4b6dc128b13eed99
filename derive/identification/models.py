"""What identification works on: the model the estimators consume (`IdentificationModel`) and the
measurements they fit (`Measurements`)."""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from derive.model.inertia import standard_names


@dataclass(frozen=True)
class IdentificationModel:
    """nq joints; regressor(q, qd, qdd) (..., nq) -> (..., nq, nb) with tau = regressor . beta;
    K (nb, ns): beta = K phi (None if unknown: no consistent estimate); the true values for simulation."""

    nq: int
    regressor: Callable
    base_names: tuple
    beta_true: np.ndarray | None = None
    K: np.ndarray | None = None
    phi_true: np.ndarray | None = None
    standard_regressor: Callable | None = None

    @property
    def nb(self) -> int:
        return len(self.base_names)

    @property
    def standard_names(self) -> tuple:
        return standard_names(self.nq)

    def describe(self, k: int, digits: int = 4) -> str:
        """Base parameter k as its combination of standard parameters, e.g. 'ZZ1 + 0.1225 M2 + ...'."""
        if self.K is None:
            return self.base_names[k]
        terms = [(c, n) for c, n in zip(self.K[k], self.standard_names) if c != 0]
        return " ".join(f"{'+' if c > 0 else '-'} {'' if abs(abs(c) - 1) < 1e-9 else f'{abs(c):.{digits}g} '}{n}"
                        for c, n in terms).lstrip("+ ")


@dataclass(frozen=True)
class Measurements:
    """Processed samples: q, qd, qdd, tau (N, nq) at times t (N,), as used for identification; valid (N, nq):
    whether joint j's equation at sample i is used (False near a velocity reversal of joint j)."""

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    tau: np.ndarray
    valid: np.ndarray
    noise_std: np.ndarray  # the simulated torque noise's standard deviation per joint, before filtering
