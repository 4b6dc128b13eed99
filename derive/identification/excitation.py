"""Excitation trajectories and simulated measurements for dynamic parameter identification.

numpy only (no scipy: the package's dependencies do not include it), deterministic (seeded).

- `FourierTrajectory`: per joint q_j(t) = q0_j + sum_k a_jk/(w_f k) sin(w_f k t) - b_jk/(w_f k) cos(w_f k t)
  (Swevers, Ganseman, Tukel, De Schutter, Van Brussel 1997), periodic with period 2 pi / w_f, with its
  exact velocity and acceleration.
- `fit_to_limits`: scales each joint's coefficients into position, velocity and acceleration limits.
- `optimize_excitation`: random search plus a (1+1) evolution-strategy refinement of the condition
  number of the stacked base regressor, every candidate first fitted to the limits.
- `butterworth`, `filtfilt`: a low-pass Butterworth filter (bilinear transform, prewarped) applied
  forward and backward (zero phase), the edges padded by odd reflection.
- `measure`: what a real robot records (torques with Gaussian noise, quantised and noisy encoder
  positions at `rate`), then velocities and accelerations by central differences of the filtered
  positions, the torques through the same filter (parallel filtering), edges dropped, decimated.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from derive.identification.models import IdentificationModel, Measurements


@dataclass(frozen=True)
class FourierTrajectory:
    """q0: (nq,), a, b: (nq, K) velocity amplitudes of harmonics 1..K of w_f (rad/s)."""

    q0: np.ndarray
    a: np.ndarray
    b: np.ndarray
    wf: float

    @property
    def period(self) -> float:
        return 2.0 * np.pi / self.wf

    def __call__(self, t):
        """(q, qd, qdd), each (len(t), nq)."""
        t = np.asarray(t, float).reshape(-1, 1, 1)
        k = np.arange(1, self.a.shape[1] + 1)
        wk = self.wf * k
        s, c = np.sin(wk * t), np.cos(wk * t)  # (N, 1, K)
        a, b = self.a[None], self.b[None]
        q = self.q0 + ((a * s - b * c) / wk).sum(-1)
        qd = (a * c + b * s).sum(-1)
        qdd = (wk * (-a * s + b * c)).sum(-1)
        return q, qd, qdd


@dataclass(frozen=True)
class Limits:
    """Joint limits: positions (lower, upper) and |velocity|, |acceleration| bounds, each (nq,)."""

    lower: np.ndarray
    upper: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray

    def __post_init__(self):
        for f in ("lower", "upper", "velocity", "acceleration"):
            object.__setattr__(self, f, np.asarray(getattr(self, f), float))

    def satisfied_by(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray, slack: float = 1e-9) -> bool:
        return bool((q >= self.lower - slack).all() and (q <= self.upper + slack).all()
                    and (np.abs(qd) <= self.velocity + slack).all() and (np.abs(qdd) <= self.acceleration + slack).all())


def fit_to_limits(a: np.ndarray, b: np.ndarray, wf: float, limits: Limits, margin: float = 0.95,
                  grid: int = 2000) -> FourierTrajectory:
    """The trajectory with q0 at the middle of each joint's range and joint j's coefficients scaled
    by one factor <= 1 so that, on a fine grid of one period, it stays within `margin` of every
    limit (position about q0, velocity, acceleration). Velocity and acceleration are linear in the
    coefficients and the position excursion about q0 is too, so one scale per joint suffices."""
    a, b = np.atleast_2d(np.asarray(a, float)), np.atleast_2d(np.asarray(b, float))
    q0 = 0.5 * (limits.lower + limits.upper)
    probe = FourierTrajectory(np.zeros_like(q0), a, b, wf)
    q, qd, qdd = probe(np.linspace(0.0, probe.period, grid, endpoint=False))
    ratios = np.stack([np.abs(q).max(0) / (0.5 * (limits.upper - limits.lower)),
                       np.abs(qd).max(0) / limits.velocity, np.abs(qdd).max(0) / limits.acceleration])
    scale = margin / np.maximum(ratios.max(0), margin)  # never enlarge
    return FourierTrajectory(q0, a * scale[:, None], b * scale[:, None], wf)


def condition_number(model: IdentificationModel, trajectory: FourierTrajectory, samples: int = 100) -> float:
    """cond(W): W the base regressor stacked over `samples` instants of one period."""
    t = np.linspace(0.0, trajectory.period, samples, endpoint=False)
    w = model.regressor(*trajectory(t)).reshape(-1, model.nb)
    s = np.linalg.svd(w, compute_uv=False)
    return float(s[0] / s[-1]) if s[-1] > 0 else np.inf


def optimize_excitation(model: IdentificationModel, limits: Limits, harmonics: int = 5, wf: float = 2 * np.pi * 0.1,
                        candidates: int = 40, iterations: int = 150, samples: int = 100,
                        seed: int = 0) -> tuple:
    """(trajectory, cond, history): minimise cond(W) over the Fourier coefficients.

    Random search over `candidates` coefficient sets (standard normal, fitted to the limits), then
    `iterations` steps of a (1+1) evolution strategy from the best (Gaussian steps, the step grown
    by 1.5 on success and shrunk by 0.9 on failure, the 1/5 rule). Deterministic for a seed."""
    rng = np.random.default_rng(seed)
    nq = model.nq

    def cost(x):
        traj = fit_to_limits(x[:, :harmonics], x[:, harmonics:], wf, limits)
        return condition_number(model, traj, samples), traj

    best_x, (best_c, best_t) = None, (np.inf, None)
    for _ in range(candidates):
        x = rng.standard_normal((nq, 2 * harmonics))
        c, traj = cost(x)
        if c < best_c:
            best_x, best_c, best_t = x, c, traj
    if best_x is None:
        raise ValueError(f"no finite-cost candidate among {candidates} (candidates must be >= 1)")
    history = [best_c]
    step = 0.3
    for _ in range(iterations):
        x = best_x + step * rng.standard_normal(best_x.shape)
        c, traj = cost(x)
        if c < best_c:
            best_x, best_c, best_t, step = x, c, traj, step * 1.5
        else:
            step *= 0.9
        history.append(best_c)
    return best_t, best_c, np.array(history)


# ---------------------------------------------------------------------------------------------
# zero-phase filtering
# ---------------------------------------------------------------------------------------------


def butterworth(order: int, cutoff: float, rate: float) -> tuple:
    """(b, a): digital low-pass Butterworth of `order`, -3 dB at `cutoff` Hz, sampled at `rate` Hz.
    Analog prototype poles on the circle of the prewarped frequency, bilinear transform, unit gain
    at DC. (scipy.signal.butter(order, cutoff, fs=rate) gives the same coefficients.)"""
    if not 0 < cutoff < rate / 2:
        raise ValueError(f"cutoff {cutoff} Hz must lie in (0, {rate / 2}) Hz")
    warped = 2.0 * rate * np.tan(np.pi * cutoff / rate)
    k = np.arange(1, order + 1)
    poles = warped * np.exp(1j * np.pi * (2 * k + order - 1) / (2 * order))
    z_poles = (2.0 * rate + poles) / (2.0 * rate - poles)
    a = np.real(np.poly(z_poles))
    b = np.real(np.poly(-np.ones(order)))
    return b * (a.sum() / b.sum()), a


def lfilter(b: np.ndarray, a: np.ndarray, x: np.ndarray, zi: np.ndarray | None = None) -> np.ndarray:
    """Direct form II transposed IIR filter along axis 0 of x; zi: (len(a) - 1, ...) state."""
    b, a = np.asarray(b, float) / a[0], np.asarray(a, float) / a[0]
    x = np.asarray(x, float)
    n = max(len(a), len(b))
    b, a = np.pad(b, (0, n - len(b))), np.pad(a, (0, n - len(a)))
    z = np.zeros((n - 1, *x.shape[1:])) if zi is None else np.array(zi, float)
    y = np.empty_like(x)
    for i, xi in enumerate(x):
        yi = b[0] * xi + z[0]
        z[:-1] = z[1:] + np.multiply.outer(b[1:-1], xi) - np.multiply.outer(a[1:-1], yi)
        z[-1] = b[-1] * xi - a[-1] * yi
        y[i] = yi
    return y


def _steady_state(b, a):
    """Initial state of `lfilter` for a unit step already in steady state (as scipy.signal.lfilter_zi)."""
    b, a = np.asarray(b, float) / a[0], np.asarray(a, float) / a[0]
    n = len(a)
    companion = np.zeros((n - 1, n - 1))
    companion[:, 0] = -a[1:]
    companion[:-1, 1:] = np.eye(n - 2)
    return np.linalg.solve(np.eye(n - 1) - companion, b[1:] - a[1:] * b[0])


def filtfilt(b: np.ndarray, a: np.ndarray, x: np.ndarray, pad: int | None = None) -> np.ndarray:
    """Zero-phase filtering along axis 0: forward, then backward, with odd reflection of `pad`
    samples at each end (default 3 max(len(a), len(b)), as scipy) and steady-state initial conditions."""
    x = np.asarray(x, float)
    pad = 3 * max(len(a), len(b)) if pad is None else pad
    if x.shape[0] <= pad:
        raise ValueError(f"{x.shape[0]} samples: need more than the padding {pad}")
    ext = np.concatenate([2 * x[:1] - x[pad:0:-1], x, 2 * x[-1:] - x[-2:-pad - 2:-1]])
    zi = _steady_state(b, a).reshape(-1, *([1] * (x.ndim - 1)))
    y = lfilter(b, a, ext, zi * ext[:1])
    y = lfilter(b, a, y[::-1], zi * y[-1:])[::-1]
    return y[pad:-pad]


# ---------------------------------------------------------------------------------------------
# simulated measurements
# ---------------------------------------------------------------------------------------------


def reversal_mask(qd: np.ndarray, guard: int) -> np.ndarray:
    """(N, nq): False within `guard` samples of a sign change of qd[:, j]. The filtered torque's Coulomb
    part fc sign(qd) passes the filter as a smoothed step that the regressor's sign(qd) cannot follow, so
    the equations near a reversal are left out (as on a real robot, where stiction rules there too)."""
    valid = np.ones(qd.shape, bool)
    flips = np.diff(np.signbit(qd), axis=0)
    for i, j in zip(*np.nonzero(flips)):
        valid[max(i - guard + 1, 0):i + guard + 1, j] = False
    return valid


def measure(model: IdentificationModel, trajectory: FourierTrajectory, duration: float, rate: float = 1000.0,
            torque_noise: float = 0.01, encoder_resolution: float = 2 * np.pi / 2 ** 20,
            encoder_noise: float | None = None, cutoff: float = 20.0, order: int = 4,
            decimation: int | None = None, edge: float = 0.5, guard: float | None = None,
            seed: int = 0) -> Measurements:
    """Simulate and process a measurement along `trajectory` for `duration` s.

    Torques: model.regressor . model.beta_true plus Gaussian noise of `torque_noise` times each
    joint's torque RMS. Positions: the exact ones plus Gaussian noise of `encoder_noise`
    (default: one encoder count) rounded to `encoder_resolution` (a 20-bit encoder; the same number in m for a
    prismatic joint). Velocity and acceleration: central differences of the positions after the
    zero-phase Butterworth filter (`order`, `cutoff` Hz); the torques go through the same filter.
    Then `edge` s are dropped at both ends, the equations within `guard` s (default 4 / cutoff) of
    a velocity reversal are marked invalid, and every `decimation`-th sample kept (default: the
    largest step whose Nyquist frequency is at least 1.25 cutoff, so that the filtered noise left
    is nearly white)."""
    rng = np.random.default_rng(seed)
    dt = 1.0 / rate
    t = np.arange(int(round(duration * rate))) * dt
    q, qd, qdd = trajectory(t)
    if model.beta_true is None:
        raise ValueError("measure simulates the torques from beta_true, which this model does not have")
    tau = np.einsum("nij,j->ni", model.regressor(q, qd, qdd), model.beta_true)
    noise_std = torque_noise * np.sqrt((tau ** 2).mean(0))
    tau_m = tau + rng.standard_normal(tau.shape) * noise_std
    enc_noise = encoder_resolution if encoder_noise is None else encoder_noise
    q_m = np.round((q + enc_noise * rng.standard_normal(q.shape)) / encoder_resolution) * encoder_resolution
    b, a = butterworth(order, cutoff, rate)
    q_f, tau_f = np.split(filtfilt(b, a, np.hstack([q_m, tau_m])), 2, axis=1)  # parallel filtering
    qd_f = np.gradient(q_f, dt, axis=0)
    qdd_f = np.gradient(qd_f, dt, axis=0)
    valid = reversal_mask(qd_f, int(round((4.0 / cutoff if guard is None else guard) * rate)))
    if decimation is None:
        decimation = max(1, int(rate / (2 * 1.25 * cutoff)))
    keep = np.arange(int(round(edge * rate)), len(t) - int(round(edge * rate)), decimation)
    return Measurements(t[keep], q_f[keep], qd_f[keep], qdd_f[keep], tau_f[keep], valid[keep], noise_std)
