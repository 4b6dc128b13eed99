"""The identification workflow (derive.identification, derive.excitation) on the SCARA and the PUMA 560:
the numeric base parameters are exact and minimal, the filters are zero-phase, the excitation stays in
its limits, least squares recovers every base parameter within 3 sigma from 1 % noise, and on poor data
the physically consistent estimate is physical where least squares is not."""
import importlib.util
import statistics
import types

import numpy as np
import pytest
import reference as ref
from generated_code import unavailable
from robot_models import shipped, shipped_generated

from derive.identification import (
    consistent,
    link_parameters,
    model_from_generated,
    ols,
    physical_margin,
    pivoted_qr,
    prediction_error,
    random_states,
    standard_parameters,
    violations,
    wls,
)
from derive.identification.excitation import (
    FourierTrajectory,
    Limits,
    butterworth,
    filtfilt,
    fit_to_limits,
    measure,
    optimize_excitation,
)
from derive.model.inertia import NSL
from derive.readers.toml import ROBOTS, load

ROBOT_NAMES = ("scara", "puma560")
PHYSICAL_TOL = 1e-7  # solver tolerance on eigenvalues, friction and armature (SI units)
HAVE_CVXPY = importlib.util.find_spec("cvxpy") is not None


@pytest.fixture
def cvxpy():
    """The consistent estimate's solver front end (the dev extra has it): skipped where it is missing,
    a failure on CI."""
    if not HAVE_CVXPY:
        unavailable("cvxpy is not installed", "pip install -e '.[dev]' or '.[identification]'")


@pytest.fixture(scope="module", autouse=True)
def one_blas_thread():
    """Small matrices on shared cores: BLAS threads only wait for each other (100x slower under load)."""
    if importlib.util.find_spec("threadpoolctl") is None:
        yield
        return
    import threadpoolctl

    with threadpoolctl.threadpool_limits(1, user_api="blas"):
        yield


@pytest.fixture(scope="module", params=ROBOT_NAMES)
def setup(request):
    """(name, model, limits, params, optimised trajectory, its condition number, identification data,
    validation data on a second trajectory); 20 s and 10 s at 1 kHz, 1 % torque noise."""
    name = request.param
    model, limits, params = shipped(name)
    traj, cond, history = optimize_excitation(model, limits, iterations=60, seed=1)
    data = measure(model, traj, 20.0, seed=2)
    other, _, _ = optimize_excitation(model, limits, candidates=1, iterations=0, seed=7)
    return types.SimpleNamespace(name=name, model=model, limits=limits, params=params, traj=traj, cond=cond,
                                 history=history, data=data, validation=measure(model, other, 10.0, seed=3))


def test_regressor_is_newton_euler(setup):
    """tau = Y_s phi_true = Y_b beta_true, against tests/reference.py's base-frame Newton-Euler."""
    robot = load(ROBOTS / f"{setup.name}.toml").robot
    chain = ref.numeric_chain(robot, setup.params)
    q, qd, qdd = random_states(setup.model.nq, 20, seed=11)
    want = np.array([ref.rnea_numeric(chain, None, *s) for s in zip(q, qd, qdd)])
    m = setup.model
    np.testing.assert_allclose(m.standard_regressor(q, qd, qdd) @ m.phi_true, want, atol=1e-10 * np.abs(want).max())
    np.testing.assert_allclose(m.regressor(q, qd, qdd) @ m.beta_true, want, atol=1e-10 * np.abs(want).max())
    if setup.name == "scara":  # the project's 56 parameters -> phi, and back
        np.testing.assert_allclose(standard_parameters(setup.params, 4), m.phi_true, atol=1e-12)
        back = link_parameters(m.phi_true, 4)
        assert max(abs(back[k] - setup.params[k]) for k in back) < 1e-12


def test_base_set_is_minimal(setup):
    """On states the reduction never saw: the base regressor has full column rank NB, NB is the numerical
    rank of the standard regressor (a clear gap in its scaled singular values), and Y_s = Y_b K."""
    m = setup.model
    states = random_states(m.nq, 300, seed=99)
    ys = m.standard_regressor(*states).reshape(-1, m.nq * NSL)
    yb = m.regressor(*states).reshape(-1, m.nb)
    s = np.linalg.svd(ys / np.where(np.linalg.norm(ys, axis=0) > 0, np.linalg.norm(ys, axis=0), 1), compute_uv=False)
    assert s[m.nb - 1] / s[0] > 1e-4 and s[m.nb] / s[0] < 1e-12, s[m.nb - 2:m.nb + 2] / s[0]
    sb = np.linalg.svd(yb / np.linalg.norm(yb, axis=0), compute_uv=False)
    assert sb[-1] / sb[0] > 1e-4
    np.testing.assert_allclose(yb @ m.K, ys, atol=1e-9 * np.abs(ys).max())
    assert {"scara": 19, "puma560": 52}[setup.name] == m.nb


def test_pivoted_qr():
    rng = np.random.default_rng(0)
    a = rng.standard_normal((40, 6)) @ rng.standard_normal((6, 9)) * np.arange(1, 10)
    r, perm = pivoted_qr(a)
    np.testing.assert_allclose(r.T @ r, a[:, perm].T @ a[:, perm], atol=1e-9 * np.abs(a).max() ** 2)
    d = np.abs(np.diag(r))
    assert (np.diff(d) <= 1e-12 * d[0]).all() and d[5] > 1e-3 * d[0] and d[6] < 1e-12 * d[0]


def test_filter_is_zero_phase_butterworth():
    """The coefficients are scipy's butter (when scipy is there); a band-limited signal comes out of
    filtfilt unchanged and undelayed, a component above the cutoff is removed."""
    b, a = butterworth(4, 20.0, 1000.0)
    try:
        from scipy import signal
    except ImportError:
        signal = None
    if signal is not None:
        b_ref, a_ref = signal.butter(4, 20.0, fs=1000.0)
        np.testing.assert_allclose(b, b_ref, rtol=1e-10)
        np.testing.assert_allclose(a, a_ref, rtol=1e-10)
    t = np.arange(4000) / 1000.0
    slow = np.column_stack([np.sin(2 * np.pi * 2.0 * t), np.cos(2 * np.pi * 0.7 * t + 1.0)])
    out = filtfilt(b, a, slow + 0.3 * np.sin(2 * np.pi * 150.0 * t)[:, None])
    assert np.abs(out - slow)[200:-200].max() < 1e-3
    if signal is not None:
        np.testing.assert_allclose(out, signal.filtfilt(b, a, slow + 0.3 * np.sin(2 * np.pi * 150.0 * t)[:, None],
                                                        axis=0), atol=1e-9)


def test_fourier_trajectory_derivatives():
    rng = np.random.default_rng(4)
    traj = FourierTrajectory(rng.standard_normal(3), rng.standard_normal((3, 4)), rng.standard_normal((3, 4)), 1.3)
    t, h = np.linspace(0, traj.period, 50), 1e-6
    q, qd, qdd = traj(t)
    np.testing.assert_allclose((traj(t + h)[0] - traj(t - h)[0]) / (2 * h), qd, atol=1e-6)
    np.testing.assert_allclose((traj(t + h)[1] - traj(t - h)[1]) / (2 * h), qdd, atol=1e-5)
    np.testing.assert_allclose(traj(t + traj.period)[0], q, atol=1e-9)  # periodic


def test_excitation_is_optimised_within_limits(setup):
    q, qd, qdd = setup.traj(np.linspace(0, setup.traj.period, 5000))
    assert setup.limits.satisfied_by(q, qd, qdd)
    assert (np.diff(setup.history) <= 0).all() and setup.history[-1] < setup.history[0]
    assert setup.cond == setup.history[-1] < {"scara": 300, "puma560": 100}[setup.name]
    again, cond, _ = optimize_excitation(setup.model, setup.limits, iterations=60, seed=1)
    assert cond == setup.cond and np.array_equal(again.a, setup.traj.a)  # deterministic


def test_fit_to_limits_scales_down_only():
    lim = Limits([-1.0], [3.0], [0.5], [0.2])
    traj = fit_to_limits([[1.0, 0.5]], [[0.0, -0.3]], 0.5, lim)
    q, qd, qdd = traj(np.linspace(0, traj.period, 4000))
    assert traj.q0[0] == 1.0 and lim.satisfied_by(q, qd, qdd)
    assert np.isclose(max(np.abs(q - 1).max() / 2, np.abs(qd).max() / 0.5, np.abs(qdd).max() / 0.2), 0.95, rtol=1e-3)


def _z(est, model):
    return (est.beta - model.beta_true) / est.std


def test_least_squares_recovers_base_parameters_within_3_sigma(setup):
    """WLS: every base parameter within 3 sigma of the truth, the sigmas not absurdly inflated (mean z^2 is
    below 1 here: the residuals hold the numerical differentiation's noise, which grows with frequency up
    to the cutoff, and little of it reaches the estimate, so sigma from the residuals is conservative);
    OLS as well within 3 of its own sigmas. WLS predicts the second trajectory's torques to within 10 % of
    the noise level."""
    m = setup.model
    est = wls(m, setup.data)
    z = _z(est, m)
    assert np.abs(z).max() < 3, dict(zip(m.base_names, np.round(z, 2)))
    assert 0.1 < (z ** 2).mean() < 2.0, (z ** 2).mean()
    assert np.abs(_z(ols(m, setup.data), m)).max() < 3
    assert (prediction_error(m, setup.validation, est.beta) < 1.1).all()
    assert (violations(m.phi_true, m.nq) >= -1e-12).all()  # the truth is physical


def test_consistent_estimate_on_good_data(setup, cvxpy):
    """With good data the constraints hardly act: the consistent estimate is physical, within 3 WLS sigma
    of the truth and predicts as well."""
    m = setup.model
    est = consistent(m, setup.data)
    assert (violations(est.phi, m.nq) >= -PHYSICAL_TOL).all()
    assert np.abs(_z(est, m)).max() < 3
    assert (prediction_error(m, setup.validation, est.beta) < 1.1).all()


def test_consistent_estimate_is_physical_where_least_squares_is_not(cvxpy):
    """A short, timid trajectory with 5 % noise: no phi at all realises the WLS estimate (every phi with
    K phi = beta_WLS breaks a constraint), the consistent estimate satisfies them all within the solver's
    tolerance and predicts a second trajectory's torques about as well (here: better on joint 3)."""
    model, limits, _ = shipped("scara")
    mid = 0.5 * (limits.lower + limits.upper)
    timid = Limits(mid + 0.2 * (limits.lower - mid), mid + 0.2 * (limits.upper - mid), 0.3 * limits.velocity,
                   0.3 * limits.acceleration)
    poor, _, _ = optimize_excitation(model, timid, candidates=5, iterations=0, seed=0)
    data = measure(model, poor, 5.0, torque_noise=0.05, seed=0)
    good, _, _ = optimize_excitation(model, limits, candidates=1, iterations=0, seed=7)
    validation = measure(model, good, 10.0, seed=3)
    ls = wls(model, data)
    assert physical_margin(model, ls.beta) < -0.1
    est = consistent(model, data)
    assert (violations(est.phi, model.nq) >= -PHYSICAL_TOL).all()
    assert physical_margin(model, est.beta) > -PHYSICAL_TOL
    e_ls, e_c = prediction_error(model, validation, ls.beta), prediction_error(model, validation, est.beta)
    assert (e_c <= 1.02 * e_ls).all(), (e_ls, e_c)


def _fake_generated(model, params, nonlinear=False):
    """A stand-in for a generated module with the regressor, from the numeric model (geometry fixed)."""
    nq = model.nq

    def base_parameters(p):
        beta = model.K @ standard_parameters(p, nq)
        return beta + (beta[0] ** 2 if nonlinear else 0.0)

    names = tuple(sorted(params))
    return types.SimpleNamespace(NQ=nq, NB=model.nb, BASE_PARAM_NAMES=model.base_names, PARAM_NAMES=names,
                                 regressor=lambda q, qd, qdd, p: model.regressor(q, qd, qdd),
                                 base_parameters=base_parameters)


def test_adapter_for_generated_modules():
    model, _, params = shipped("scara")
    adapted = model_from_generated(_fake_generated(model, params), params)
    np.testing.assert_allclose(adapted.K, model.K, atol=1e-9)
    np.testing.assert_allclose(adapted.beta_true, model.beta_true, atol=1e-12)
    q, qd, qdd = random_states(4, 5, seed=1)
    np.testing.assert_allclose(adapted.regressor(q, qd, qdd), model.regressor(q, qd, qdd))
    with pytest.raises(ValueError, match="not linear"):
        model_from_generated(_fake_generated(model, params, nonlinear=True), params)
    geometry_only = _fake_generated(model, params)
    geometry_only.PARAM_NAMES = ("l1", "l2", "d2", "g")
    assert model_from_generated(geometry_only, params).K is None


def test_velocity_reversals_must_be_left_out():
    """Without the guard around velocity reversals, the filtered Coulomb steps that sign(qd) cannot follow
    bias the estimate beyond its sigmas: the 3-sigma test above can fail."""
    model, limits, _ = shipped("scara")
    traj, _, _ = optimize_excitation(model, limits, candidates=10, iterations=0, seed=1)
    z = _z(wls(model, measure(model, traj, 20.0, guard=0.0, seed=2)), model)
    assert np.abs(z).max() > 4  # (5.7 here; sigma grows too, from the misfit in the residuals)


def test_regularisation_picks_the_phi_nearest_the_prior(setup, cvxpy):
    """A prior only chooses among the phi with the same beta: beta stays, phi moves to the prior's side."""
    m = setup.model
    free, near = consistent(m, setup.data), consistent(m, setup.data, prior=m.phi_true, regularization=1e-3)
    np.testing.assert_allclose(near.beta, free.beta, atol=0.1 * free.std.min())
    assert (violations(near.phi, m.nq) >= -PHYSICAL_TOL).all()
    assert np.linalg.norm(near.phi - m.phi_true) < np.linalg.norm(free.phi - m.phi_true)


@pytest.mark.slow
@pytest.mark.parametrize("name", ROBOT_NAMES)
def test_the_generated_regressor_identifies_every_base_parameter_within_3_sigma(name):
    """The workflow on the generated module (regressor, base_parameters, symbolic base set): as many base
    parameters as the numeric reference finds (Pinocchio's regressor reduced by QR), the same torques from
    them, and with 1 % torque noise every estimate within 3 sigma of base_parameters(p) where that is a
    sound test, else within the family-wise 1 % bound: of NB independent unit Gaussians, all fall within
    3 sigma with probability 0.9973^NB (95 % for the SCARA's 19, 87 % for the PUMA's 52, whose z of one
    seed reaches 3.5 in XY3R with mean z^2 = 1.06), and all within Phi^-1(1 - 0.005 / NB) (3.9 for 52)
    with probability 99 %."""
    model, limits, _ = shipped_generated(name)
    reference, _, _ = shipped(name)
    assert model.nb == reference.nb
    q, qd, qdd = random_states(model.nq, 20, seed=4)
    np.testing.assert_allclose(model.regressor(q, qd, qdd) @ model.beta_true,
                               reference.regressor(q, qd, qdd) @ reference.beta_true, rtol=1e-9, atol=1e-9)
    traj, _, _ = optimize_excitation(model, limits, iterations=60, seed=1)  # as the setup fixture
    z = _z(wls(model, measure(model, traj, 20.0, seed=2)), model)
    bound = max(3.0, statistics.NormalDist().inv_cdf(1 - 0.005 / model.nb)) if model.nb > 20 else 3.0
    assert np.abs(z).max() < bound, dict(zip(model.base_names, np.round(z, 2)))
    assert 0.3 < (z ** 2).mean() < 2.0, (z ** 2).mean()  # neither biased nor with inflated sigmas
