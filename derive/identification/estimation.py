"""Numeric dynamic parameter identification: base parameters, least squares, physically consistent estimate.

Conventions (docs/conventions.md for the robots' own 56-entry parameter vector):

- Standard parameters phi (NS = 13 NQ), per link i in this order (STANDARD_FIELDS, names "M1", "MX1", ...):
  M, MX, MY, MZ (first moments m c), XX, XY, XZ, YY, YZ, ZZ (entries of the inertia tensor about the origin
  of DH frame i, in its axes: I_O = I_C + m (|c|^2 1 - c c^T), the barycentric set), FV, FC, IA (viscous and
  Coulomb friction, armature of joint i): tau_i += FV qd_i + FC sign(qd_i) + IA qdd_i.
  `standard_parameters` / `link_parameters` convert from / to the project's m, cx, ..., Izz (about the
  centre of mass), fv, fc, Ia.
- Base parameters beta = K phi (NB): the combinations the joint torques determine; tau = Y_b(q, qd, qdd) beta.
- `IdentificationModel` is what the estimators consume. `numeric_model` builds one from Pinocchio (a numeric
  stand-in for the generated regressor); `model_from_generated` adapts a generated module providing
  `regressor(q, qd, qdd, p)`, `base_parameters(p)`, `BASE_PARAM_NAMES`, `NB`, `NQ`, `PARAM_NAMES`.

Estimators (Gautier's practice): `ols`, `wls` (rows weighted by the inverse of each joint's noise standard
deviation, estimated from the OLS residuals), both with covariance sigma^2 (W^T W)^-1; `consistent` (Wensing,
Kim, Slotine 2017: every link's pseudo-inertia positive semi-definite, friction and armature >= 0, solved by
cvxpy over phi with beta = K phi); `physical_margin` tells whether any phi realises a beta.
"""
from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from types import ModuleType
from typing import Any, cast

import numpy as np

from derive.identification.models import IdentificationModel, Measurements
from derive.model.inertia import NSL, about_origin, entries, moved_inertia, standard_names, tensor

PIN_ORDER = (0, 1, 2, 3, 4, 5, 7, 6, 8, 9)  # ours -> Pinocchio's (m, mc, Ixx, Ixy, Iyy, Ixz, Iyz, Izz); a swap, so also back
# |R_kk| / |R_00| below this (columns scaled to unit norm) is a dependent column. For the shipped robots the
# smallest kept ratio is about 0.5 (400 random states) and the largest dropped one about 1e-15: the tolerance
# sits deep in the gap.
RANK_TOLERANCE = 1e-8


# ---------------------------------------------------------------------------------------------
# standard parameters
# ---------------------------------------------------------------------------------------------


def move_inertia(phi10: np.ndarray, rotation: np.ndarray, translation: np.ndarray) -> np.ndarray:
    """The barycentric parameters (our order) of a body in frame B from those in frame A, where
    x_B = R x_A + p: h' = R h + m p, I' = R I R^T + 2 (p.Rh) 1 - (Rh p^T + p (Rh)^T) + m (|p|^2 1 - p p^T).
    Linear in phi10 (for any vector, physical or not)."""
    m, h, inertia = phi10[0], np.asarray(phi10[1:4], float), tensor(phi10[4:10])
    first, moved = moved_inertia(m, h, inertia, np.asarray(rotation, float), np.asarray(translation, float))
    return np.concatenate([[m], first, entries(moved)])


def standard_parameters(params: Mapping[str, float], nq: int) -> np.ndarray:
    """phi from the project's per-link names m{i}, cx{i}, ..., Izz{i} (about the centre of mass), fv{i}, fc{i}, Ia{i}."""
    phi = []
    for i in range(1, nq + 1):
        m = params[f"m{i}"]
        c = np.array([params[f"c{a}{i}"] for a in "xyz"])
        i_c = tensor([float(params[f"I{k}{i}"]) for k in ("xx", "xy", "xz", "yy", "yz", "zz")])
        phi += [m, *(m * c), *entries(about_origin(i_c, m, c)), params[f"fv{i}"], params[f"fc{i}"], params[f"Ia{i}"]]
    return np.array(phi, float)


def link_parameters(phi: np.ndarray, nq: int) -> dict:
    """The inverse of `standard_parameters` (every mass must be nonzero)."""
    out = {}
    for i in range(1, nq + 1):
        v = np.asarray(phi[(i - 1) * NSL:i * NSL], float)
        m, c = v[0], v[1:4] / v[0]
        i_c = about_origin(tensor(v[4:10]), -m, c)  # Steiner backwards: the mass taken out again
        out.update({f"m{i}": m, f"cx{i}": c[0], f"cy{i}": c[1], f"cz{i}": c[2], f"fv{i}": v[10], f"fc{i}": v[11],
                    f"Ia{i}": v[12]})
        out.update({f"I{k}{i}": e for k, e in zip(("xx", "xy", "xz", "yy", "yz", "zz"), entries(i_c))})
    return out


def pseudo_inertia(phi10: np.ndarray) -> np.ndarray:
    """J = [[Sigma, h], [h^T, m]], Sigma = tr(I)/2 1 - I: positive semi-definite iff some mass distribution has
    these parameters (Wensing, Kim, Slotine 2017)."""
    m, h, inertia = phi10[0], np.asarray(phi10[1:4]), tensor(phi10[4:10])
    j = np.zeros((4, 4))
    j[:3, :3] = 0.5 * np.trace(inertia) * np.eye(3) - inertia
    j[:3, 3] = j[3, :3] = h
    j[3, 3] = m
    return j


def violations(phi: np.ndarray, nq: int) -> np.ndarray:
    """Per link: (smallest eigenvalue of J, FV, FC, IA); a physical phi has all >= 0 (nq, 4)."""
    out = []
    for i in range(nq):
        v = phi[i * NSL:(i + 1) * NSL]
        out.append([np.linalg.eigvalsh(pseudo_inertia(v))[0], v[10], v[11], v[12]])
    return np.array(out)


# ---------------------------------------------------------------------------------------------
# base parameters, numerically
# ---------------------------------------------------------------------------------------------


def pivoted_qr(a: np.ndarray) -> tuple:
    """(R, perm): Householder QR with column pivoting (Businger-Golub) of a (m >= n), a[:, perm] = Q R."""
    # same R up to signs, a square problem; numpy's stubs type mode="r" as the (Q, R) pair, it returns R alone
    r = cast(np.ndarray, np.linalg.qr(np.asarray(a, float), mode="r")).copy()
    n = r.shape[1]
    perm = np.arange(n)
    for k in range(min(r.shape)):
        j = k + int(np.argmax(np.linalg.norm(r[k:, k:], axis=0)))
        r[:, [k, j]], perm[[k, j]] = r[:, [j, k]], perm[[j, k]]
        x = r[k:, k]
        norm = np.linalg.norm(x)
        if norm == 0:
            break
        v = x.copy()
        v[0] += np.copysign(norm, x[0])
        v /= np.linalg.norm(v)
        r[k:, k:] -= 2 * np.outer(v, v @ r[k:, k:])
        r[k + 1:, k] = 0.0
    return r, perm


def base_reduction(stacked: np.ndarray, tolerance: float = RANK_TOLERANCE) -> tuple:
    """(independent columns, K) of a stacked standard regressor (rows, ns): Y phi = Y[:, cols] K phi.

    Columns are scaled to unit norm (zero columns kept), then QR with column pivoting; the rank is the
    number of |R_kk| > tolerance |R_00|. With Y P = [Y1 Y2] (P the pivoting), Y2 = Y1 R11^-1 R12, so
    beta = phi_1 + D1 R11^-1 R12 D2^-1 phi_2 (D the column scaling), K = [I, D1 R11^-1 R12 D2^-1] in
    the permuted order; entries below 1e-10 of the largest are set to 0."""
    norms = np.linalg.norm(stacked, axis=0)
    scale = np.where(norms > 0, norms, 1.0)
    r, perm = pivoted_qr(stacked / scale)
    diag = np.abs(np.diag(r))
    rank = int((diag > tolerance * diag[0]).sum())
    cols, rest = np.sort(perm[:rank]), perm[rank:]  # base parameters in the standard order
    order = np.argsort(perm[:rank])
    coupling = np.linalg.solve(r[:rank, :rank], r[:rank, rank:])[order] * scale[rest] / scale[cols][:, None]
    k = np.zeros((rank, stacked.shape[1]))
    k[:, cols] = np.eye(rank)
    k[:, rest] = coupling
    k[np.abs(k) < 1e-10 * np.abs(k).max()] = 0.0
    return cols, k


def random_states(nq: int, n: int, seed: int = 0) -> tuple:
    """(q, qd, qdd): n random states (q uniform in [-pi, pi], qd and qdd standard normal)."""
    rng = np.random.default_rng(seed)
    return rng.uniform(-np.pi, np.pi, (n, nq)), rng.standard_normal((n, nq)), rng.standard_normal((n, nq))


class StandardRegressor:
    """Y(q, qd, qdd) as returned by `pinocchio_standard_regressor`, with the link frames it was built for."""

    def __init__(self, function: Callable[..., np.ndarray], link_frames: list):
        self.function = function
        self.link_frames = link_frames

    def __call__(self, q, qd, qdd) -> np.ndarray:
        return self.function(q, qd, qdd)


def pinocchio_standard_regressor(model: Any, link_frames: list | None = None) -> StandardRegressor:
    """Y(q, qd, qdd) (..., nq, ns) for phi of link frames placed at `link_frames[i]` (SE3, x_joint =
    R x_link + p; default: Pinocchio frames "dh{i}" if the model has them, else the joint frames).

    Pinocchio's columns (computeJointTorqueRegressor) are for (m, mc, Ixx, Ixy, Iyy, Ixz, Iyz, Izz) about
    the joint frame's origin in its axes; they are mapped by move_inertia (link frame -> joint frame) and
    reordered; friction and armature columns are qd_i, sign(qd_i), qdd_i on row i."""
    import pinocchio as pin

    nq = model.nv
    if link_frames is None:
        link_frames = [model.frames[model.getFrameId(f"dh{i}")].placement if model.existFrame(f"dh{i}")
                       else pin.SE3.Identity() for i in range(1, nq + 1)]
    maps = np.array([[move_inertia(e, f.rotation, f.translation)[list(PIN_ORDER)] for e in np.eye(10)]
                     for f in link_frames]).transpose(0, 2, 1)  # (nq, 10 pinocchio, 10 ours)
    data = model.createData()

    def regressor(q, qd, qdd):
        q, qd, qdd = (np.asarray(x, float) for x in (q, qd, qdd))
        shape = q.shape[:-1]
        flat = [x.reshape(-1, nq) for x in (q, qd, qdd)]
        ypin = np.array([pin.computeJointTorqueRegressor(model, data, *s) for s in zip(*flat)])
        y = np.einsum("nrlp,lpc->nrlc", ypin.reshape(-1, nq, nq, 10), maps)
        eye = np.eye(nq)
        friction = np.stack([eye * flat[1][:, None, :], eye * np.sign(flat[1])[:, None, :],
                             eye * flat[2][:, None, :]], axis=-1)
        return np.concatenate([y, friction], axis=-1).reshape(*shape, nq, nq * NSL)

    return StandardRegressor(regressor, link_frames)


def numeric_model(model: Any, fv: Sequence[float], fc: Sequence[float], link_frames: list | None = None, samples: int = 400,
                  seed: int = 0) -> IdentificationModel:
    """The numeric stand-in: a Pinocchio chain (one joint of one degree of freedom per link, link i's inertia
    on joint i, armature set; as tests/reference.py builds it) plus friction fv, fc -> the base parameters by
    `base_reduction` of the standard regressor over `samples` random states. phi_true from the model."""
    ys = pinocchio_standard_regressor(model, link_frames)
    nq = model.nv
    standard: list[float] = []
    for i, frame in enumerate(ys.link_frames, start=1):
        pi_joint = np.asarray(model.inertias[i].toDynamicParameters())[list(PIN_ORDER)]  # our order
        inv = frame.inverse()
        standard += [*move_inertia(pi_joint, inv.rotation, inv.translation), fv[i - 1], fc[i - 1], model.armature[i - 1]]
    phi = np.array(standard)
    cols, k = base_reduction(ys(*random_states(nq, samples, seed)).reshape(-1, nq * NSL))
    names = tuple(standard_names(nq)[c] for c in cols)
    return IdentificationModel(nq=nq, regressor=lambda q, qd, qdd: ys(q, qd, qdd)[..., cols], base_names=names,
                               beta_true=k @ phi, K=k, phi_true=phi, standard_regressor=ys)


def model_from_generated(module: ModuleType, params: Mapping[str, float]) -> IdentificationModel:
    """Adapter for a generated module with regressor(q, qd, qdd, p) -> (..., NQ, NB), base_parameters(p) -> (NB,),
    BASE_PARAM_NAMES, NB, NQ, PARAM_NAMES; `params` fixes the geometry (and is the truth for simulation; its
    masses must be nonzero, K is found around it).

    If PARAM_NAMES holds every link's m{i}, ..., Ia{i}, K is found from base_parameters: beta(phi) is linear in
    phi (a base parameter is a combination of barycentric parameters with geometric coefficients), so column k
    is beta(phi0 + h e_k) - beta(phi0) over h; linearity (no offset, beta(phi0) = K phi0) is checked."""
    nq, nb, p = module.NQ, module.NB, dict(params)
    names = tuple(module.BASE_PARAM_NAMES)
    if len(names) != nb:
        raise ValueError(f"BASE_PARAM_NAMES has {len(names)} names, NB = {nb}")
    fields = [f"{f}{i}" for i in range(1, nq + 1) for f in ("m", "cx", "cy", "cz", "Ixx", "Ixy", "Ixz", "Iyy",
                                                             "Iyz", "Izz", "fv", "fc", "Ia")]
    k = phi0 = None
    if set(fields) <= set(module.PARAM_NAMES):
        phi0 = standard_parameters(p, nq)

        def beta(phi):
            return np.asarray(module.base_parameters({**p, **link_parameters(phi, nq)}), float)

        b0, steps = beta(phi0), np.maximum(np.abs(phi0), 1e-2) * 0.5
        k = np.column_stack([(beta(phi0 + h * e) - b0) / h for h, e in zip(steps, np.eye(len(phi0)))])
        offset = np.abs(k @ phi0 - b0) > 1e-8 * max(float(np.linalg.norm(b0)), 1.0)
        if offset.any():
            raise ValueError(f"base_parameters is not linear in the barycentric parameters (entries "
                             f"{[names[i] for i in np.flatnonzero(offset)]}): no K")
    return IdentificationModel(nq=nq, regressor=lambda q, qd, qdd: np.asarray(module.regressor(q, qd, qdd, p)),
                               base_names=names, beta_true=np.asarray(module.base_parameters(p), float), K=k,
                               phi_true=phi0)


# ---------------------------------------------------------------------------------------------
# estimates
# ---------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Estimate:
    """beta with its covariance and standard deviations; sigma: each joint's noise standard deviation
    as estimated from the residuals (the same for every joint for OLS)."""

    method: str
    beta: np.ndarray
    cov: np.ndarray
    sigma: np.ndarray
    phi: np.ndarray | None = None

    @property
    def std(self) -> np.ndarray:
        return np.sqrt(np.diag(self.cov))


def _rows(model: IdentificationModel, meas) -> tuple:
    """(A (M, nb), b (M,), joint (M,)): the valid equations of processed measurements (meas.valid, if
    it has one, selects them), each row's joint index."""
    w, tau = model.regressor(meas.q, meas.qd, meas.qdd), np.asarray(meas.tau, float)
    valid = getattr(meas, "valid", None)
    valid = np.ones(tau.shape, bool) if valid is None else np.asarray(valid, bool)
    joint = np.broadcast_to(np.arange(model.nq), tau.shape)[valid]
    return w[valid], tau[valid], joint


def _weighted_ls(a, b, weights) -> tuple:
    a, b = a * weights[:, None], b * weights
    beta, *_ = np.linalg.lstsq(a, b, rcond=None)
    s2 = float(((a @ beta - b) ** 2).sum() / (a.shape[0] - a.shape[1]))
    return beta, s2 * np.linalg.inv(a.T @ a)


def ols(model: IdentificationModel, meas: Measurements) -> Estimate:
    """Ordinary least squares, cov = sigma^2 (W^T W)^-1, sigma^2 = |residual|^2 / (rows - nb)."""
    a, b, joint = _rows(model, meas)
    beta, cov = _weighted_ls(a, b, np.ones(len(b)))
    sigma = np.full(model.nq, np.sqrt(((b - a @ beta) ** 2).sum() / (len(b) - model.nb)))
    return Estimate("OLS", beta, cov, sigma)


def joint_noise(model: IdentificationModel, meas: Measurements, beta: np.ndarray) -> np.ndarray:
    """Gautier's per-joint noise estimate: sigma_j^2 = |rho_j|^2 / (r_j - c_j), r_j the rows of joint j and
    c_j the base parameters they see (nonzero columns)."""
    a, b, joint = _rows(model, meas)
    rho = b - a @ beta
    sigma = np.empty(model.nq)
    for j in range(model.nq):
        rows = joint == j
        seen = int((np.abs(a[rows]).max(axis=0) > 0).sum()) if rows.any() else 0
        sigma[j] = np.sqrt((rho[rows] ** 2).sum() / max(rows.sum() - seen, 1))
    return sigma


def wls(model: IdentificationModel, meas: Measurements) -> Estimate:
    """Weighted least squares: rows of joint j weighted by 1/sigma_j (from the OLS residuals), then
    cov = s^2 (W_w^T W_w)^-1 with s^2 the weighted residual variance (close to 1)."""
    sigma = joint_noise(model, meas, ols(model, meas).beta)
    a, b, joint = _rows(model, meas)
    beta, cov = _weighted_ls(a, b, 1.0 / sigma[joint])
    return Estimate("WLS", beta, cov, sigma)


def _link_constraints(cp, phi, nq, margin=0.0):
    cons = []
    for i in range(nq):
        v = phi[i * NSL:(i + 1) * NSL]
        inertia = cp.bmat([[v[4], v[5], v[6]], [v[5], v[7], v[8]], [v[6], v[8], v[9]]])
        sigma = 0.5 * cp.trace(inertia) * np.eye(3) - inertia
        h = cp.reshape(v[1:4], (3, 1), order="F")
        j = cp.bmat([[sigma, h], [h.T, cp.reshape(v[0], (1, 1), order="F")]])
        cons += [0.5 * (j + j.T) >> margin * np.eye(4), v[10] >= margin, v[11] >= margin, v[12] >= margin]
    return cons


def _solve(cp, problem):
    for solver in ("CLARABEL", "SCS"):
        if solver in cp.installed_solvers():
            problem.solve(solver=solver)
            if problem.status in ("optimal", "optimal_inaccurate"):
                return problem
    raise RuntimeError(f"no solver solved the problem (status {problem.status})")


def consistent(model: IdentificationModel, meas: Measurements, sigma: np.ndarray | None = None,
               prior: np.ndarray | None = None, regularization: float = 0.0) -> Estimate:
    """The physically consistent estimate: phi minimising |L (W K phi - tau)|^2 + lambda |N (phi - phi0)|^2 subject
    to every link's pseudo-inertia >= 0 (so m >= 0) and FV, FC, IA >= 0; L weights joint j's rows by 1/sigma_j
    (default: from the OLS residuals, as WLS), so the first term is a chi-square (about the number of rows at
    the optimum). The optional regulariser (lambda = `regularization`, in chi-square per unit of phi^2) acts
    only on the part of phi - phi0 in K's null space (N: its basis): it picks, among the phi with the same beta,
    the one nearest the prior phi0 (default 0), and moves beta only where a constraint is active; keep it
    small against 1. Returns beta = K phi and the phi found (without a regulariser, one of many with that
    beta); cov is that of the WLS estimate (the constraints only shrink it)."""
    import cvxpy as cp

    if model.K is None:
        raise ValueError("the model has no K (beta = K phi): no physically consistent estimate")
    ref = wls(model, meas)
    sigma = ref.sigma if sigma is None else np.asarray(sigma, float)
    a, b, joint = _rows(model, meas)
    q, r = np.linalg.qr(a / sigma[joint][:, None])
    c = q.T @ (b / sigma[joint])
    ak = r @ model.K
    phi0 = np.zeros(model.K.shape[1]) if prior is None else np.asarray(prior, float)
    null = np.linalg.svd(model.K)[2][model.nb:]  # rows: a basis of K's null space
    phi = cp.Variable(model.K.shape[1])
    objective = cp.sum_squares(ak @ phi - c) + regularization * cp.sum_squares(null @ (phi - phi0))
    _solve(cp, cp.Problem(cp.Minimize(objective), _link_constraints(cp, phi, model.nq)))
    return Estimate("consistent", model.K @ phi.value, ref.cov, sigma, phi=np.array(phi.value))


def physical_margin(model: IdentificationModel, beta: np.ndarray) -> float:
    """max t <= 0 such that some phi with K phi = beta has every pseudo-inertia >= t 1 and FV, FC, IA >= t:
    0 if beta is physically realisable, negative (by how much, in the parameters' units) if no phi is."""
    import cvxpy as cp

    if model.K is None:
        raise ValueError("the model has no K (beta = K phi): physicality of beta is undefined")

    phi, t = cp.Variable(model.K.shape[1]), cp.Variable()
    cons = [model.K @ phi == np.asarray(beta, float), t <= 0] + _link_constraints(cp, phi, model.nq, margin=t)
    problem = _solve(cp, cp.Problem(cp.Maximize(t), cons))
    return float(problem.value)


def prediction_error(model: IdentificationModel, meas: Measurements, beta: np.ndarray) -> np.ndarray:
    """Per joint, the RMS of tau - W beta over that of tau - W beta_true (the noise left in the processed
    measurements): 1 for a perfect estimate, slightly above for a good one."""
    a, b, joint = _rows(model, meas)
    err, noise = (np.bincount(joint, (b - a @ x) ** 2, model.nq) for x in (beta, model.beta_true))
    return np.sqrt(err / noise)
