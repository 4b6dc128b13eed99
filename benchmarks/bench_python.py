"""The Python benchmark: the generated numpy module (generated/python/scara.py) over whole
trajectories, against pinocchio.rnea called in a Python loop and against the numpy numeric
Newton-Euler of the tests (tests/reference.py::rnea_numeric).

The generated module broadcasts over batch axes, so a trajectory can go in whole or in chunks
(`chunked`), which keeps its temporaries in cache; one sample (arrays of shape (4,), lists or
tuples) takes its Python-float path instead of numpy (`one_at_a_time`, and the single-sample
timings). Every caller here returns the joint forces it computed, so
tests/test_benchmark_harness.py can check that they agree with Pinocchio.
"""
from __future__ import annotations

import functools
import importlib.util
import statistics
import time
from collections.abc import Callable

import harness
import numpy as np

CHUNK = 16384  # samples per call when the caller cuts the trajectory itself (the module cuts it again)
CHUNK_SWEEP = (2048, 4096, 8192, 16384, 65536)  # values of the module's own CHUNK, over one call


def generated_module(text: str | None = None):
    """The generated numpy module, imported from `text` (a snapshot of generated/python/scara.py,
    written under build/bench/) or from the file itself (it is not a package module)."""
    path = harness.ROOT / "generated" / "python" / "scara.py"
    if text is not None:
        path = harness.BUILD / "python" / "scara.py"
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    spec = importlib.util.spec_from_file_location("scara_generated", path)
    if spec is None or spec.loader is None:
        raise ImportError(f"cannot import {spec and spec.origin} as a module")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def trajectory(n: int, seed: int = 7) -> tuple:
    """(q, qd, qdd), each (n, 4): a smooth joint trajectory, sums of two sines per joint (d3 kept
    in [0.02, 0.28] m), with its exact derivatives."""
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, 20.0, n)[:, None]
    amplitude, omega, phase = rng.uniform(0.2, 1.5, (2, 4)), rng.uniform(0.3, 3.0, (2, 4)), rng.uniform(0, 6.3, (2, 4))
    amplitude[:, 2] = 0.06
    q = np.full((n, 4), [0.0, 0.0, 0.15, 0.0])
    qd, qdd = np.zeros((n, 4)), np.zeros((n, 4))
    for a, w, f in zip(amplitude, omega, phase):
        q += a * np.sin(w * t + f)
        qd += a * w * np.cos(w * t + f)
        qdd -= a * w * w * np.sin(w * t + f)
    return q, qd, qdd


def whole(scara, p, q, qd, qdd) -> np.ndarray:
    """The generated inverse dynamics over the whole trajectory in one call."""
    return scara.inverse_dynamics(q, qd, qdd, p)


def chunked(scara, p, q, qd, qdd, chunk: int = CHUNK) -> np.ndarray:
    """The generated inverse dynamics, `chunk` samples per call."""
    tau = np.empty(q.shape)
    for s in range(0, len(q), chunk):
        tau[s:s + chunk] = scara.inverse_dynamics(q[s:s + chunk], qd[s:s + chunk], qdd[s:s + chunk], p)
    return tau


def with_module_chunk(scara, chunk: int, fn):
    """fn() with the generated module's CHUNK (the samples it evaluates at a time) set to `chunk`."""
    saved, scara.CHUNK = scara.CHUNK, chunk
    try:
        return fn()
    finally:
        scara.CHUNK = saved


def grouped_chunked(scara, beta, q, qd, qdd, chunk: int = CHUNK) -> np.ndarray:
    """The generated grouped inverse dynamics (beta = grouped_parameters(p) once), in chunks."""
    tau = np.empty(q.shape)
    for s in range(0, len(q), chunk):
        tau[s:s + chunk] = scara.inverse_dynamics_grouped(q[s:s + chunk], qd[s:s + chunk], qdd[s:s + chunk], beta)
    return tau


def one_at_a_time(scara, p, q, qd, qdd, form=np.asarray) -> np.ndarray:
    """The generated inverse dynamics, one call per sample (its Python-float path), each argument
    converted by `form` (np.asarray: arrays of shape (4,); list: lists of floats)."""
    return np.array([scara.inverse_dynamics(form(x), form(y), form(z), p) for x, y, z in zip(q, qd, qdd)])


def pinocchio_loop(model, data, q, qd, qdd) -> list:
    """pinocchio.rnea, one Python call per sample, its results kept as a list (the quickest loop we
    found: no per-sample store into an array). Pinocchio's rnea has no friction: it is left out."""
    import pinocchio as pin

    rnea = pin.rnea
    return [rnea(model, data, x, y, z) for x, y, z in zip(q, qd, qdd)]


def numeric_loop(chain, q, qd, qdd) -> np.ndarray:
    """The tests' numpy Newton-Euler, one call per sample (friction included)."""
    import reference

    return np.array([reference.rnea_numeric(chain, None, q[i], qd[i], qdd[i]) for i in range(len(q))])


def friction(p: dict, qd: np.ndarray) -> np.ndarray:
    """fv qd + fc sign(qd) per joint: what the generated code adds to Pinocchio's rnea."""
    fv = np.array([p[f"fv{j}"] for j in range(1, 5)])
    fc = np.array([p[f"fc{j}"] for j in range(1, 5)])
    return fv * qd + fc * np.sign(qd)


def mismatch(a: np.ndarray, b: np.ndarray) -> float:
    """max |a - b| / max(1, |b|), over all samples."""
    return float(np.max(np.abs(a - b)) / max(1.0, float(np.max(np.abs(b)))))


def check(scara, p, model, data, chain, n: int = 256) -> dict:
    """Every caller against Pinocchio (plus friction) on the first n samples of a trajectory:
    {caller: error}. Chunks of 64 samples, so the chunked callers do cut the trajectory."""
    q, qd, qdd = trajectory(n)
    reference = np.array(pinocchio_loop(model, data, q, qd, qdd)) + friction(p, qd)
    results = {"whole": whole(scara, p, q, qd, qdd), "chunked": chunked(scara, p, q, qd, qdd, 64),
               "one sample per call": one_at_a_time(scara, p, q, qd, qdd),
               "one sample per call, lists": one_at_a_time(scara, p, q, qd, qdd, list),
               "numeric recursion": numeric_loop(chain, q[:32], qd[:32], qdd[:32])}
    if hasattr(scara, "inverse_dynamics_grouped"):
        results["grouped chunked"] = grouped_chunked(scara, scara.grouped_parameters(p), q, qd, qdd, 64)
    return {name: mismatch(tau, reference[:len(tau)]) for name, tau in results.items()}


def _seconds(fn) -> float:
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def interleaved_medians(jobs: dict, repeats: int) -> dict:
    """{key: median seconds of fn()} for jobs {key: fn}, timed in rounds (one run of every job per
    round, the order rotating), so that a slow spell of a shared machine hits all of them alike."""
    times: dict[object, list[float]] = {key: [] for key in jobs}
    keys = list(jobs)
    for r in range(repeats):
        for k in range(len(keys)):
            key = keys[(k + r) % len(keys)]
            times[key].append(_seconds(jobs[key]))
    return {key: statistics.median(t) for key, t in times.items()}


def trajectory_jobs(scara, p, beta, model, data, chain, sizes, pinocchio_samples, numeric_samples) -> dict:
    """{(method, samples): fn} of every per-sample measurement, the chunk sweep included."""
    q, qd, qdd = trajectory(max(sizes))
    jobs: dict[tuple[str, int], Callable[[], object]] = {}
    for n in sizes:
        args = (q[:n], qd[:n], qdd[:n])
        jobs[("generated numpy, one call", n)] = functools.partial(whole, scara, p, *args)
        jobs[(f"generated numpy, chunks of {CHUNK}", n)] = functools.partial(chunked, scara, p, *args)
        if beta is not None:
            jobs[(f"generated numpy grouped, chunks of {CHUNK}", n)] = functools.partial(grouped_chunked, scara, beta, *args)
    for chunk in CHUNK_SWEEP:
        jobs[(f"sweep {chunk}", max(sizes))] = functools.partial(
            with_module_chunk, scara, chunk, lambda: whole(scara, p, q, qd, qdd))
    a = (q[:pinocchio_samples], qd[:pinocchio_samples], qdd[:pinocchio_samples])
    jobs[("pinocchio.rnea in a Python loop", pinocchio_samples)] = lambda: pinocchio_loop(model, data, *a)
    b = (q[:numeric_samples], qd[:numeric_samples], qdd[:numeric_samples])
    jobs[("numeric recursion of the tests (numpy, per sample)", numeric_samples)] = lambda: numeric_loop(chain, *b)
    return jobs


def single_jobs(scara, p, beta, model, data, chain, calls: int = 200) -> dict:
    """{method: fn} running `calls` single-sample calls each (what a control loop pays per cycle):
    the generated module's Python-float path with arrays of shape (4,) and with lists, and for
    comparison its numpy path on a batch of one sample."""
    import pinocchio as pin

    def repeated(fn, *args):
        return lambda: [fn(*args) for _ in range(calls)]

    one = tuple(x[0] for x in trajectory(1))
    lists, batch_of_one = tuple(x.tolist() for x in one), tuple(x[None] for x in one)
    jobs = {"generated inverse_dynamics, one sample as arrays of shape (4,)": repeated(scara.inverse_dynamics, *one, p),
            "generated inverse_dynamics, one sample as lists": repeated(scara.inverse_dynamics, *lists, p)}
    if beta is not None:
        jobs["generated inverse_dynamics_grouped, one sample as arrays of shape (4,)"] = (
            repeated(scara.inverse_dynamics_grouped, *one, beta))
    jobs["generated inverse_dynamics, a batch of one sample, shape (1, 4): the numpy path"] = (
        repeated(scara.inverse_dynamics, *batch_of_one, p))
    jobs["pinocchio.rnea"] = repeated(pin.rnea, model, data, *one)
    jobs["numeric recursion"] = lambda: [chain_call(chain, one) for _ in range(calls // 10)]
    return jobs


def run(code: str | None = None, sizes=(100_000, 1_000_000), pinocchio_samples=20_000, numeric_samples=500,
        repeats=9) -> dict:
    """Check, then time every caller of the generated module (`code`, default generated/ now):
    {"checks": ..., "rows": [(method, samples, median us/sample)], "single": {method: us per call},
    "sweep": {chunk: us/sample}}, medians over `repeats` rounds."""
    scara = generated_module(code)
    _, p, model, data, chain = harness.robot_and_parameters()
    beta = scara.grouped_parameters(p) if hasattr(scara, "grouped_parameters") else None
    result = {"checks": check(scara, p, model, data, chain), "rows": [], "single": {}, "sweep": {},
              "module_chunk": scara.CHUNK}
    medians = interleaved_medians(
        trajectory_jobs(scara, p, beta, model, data, chain, sizes, pinocchio_samples, numeric_samples), repeats)
    for (name, n), seconds in medians.items():
        if name.startswith("sweep "):
            result["sweep"][int(name.split()[1])] = 1e6 * seconds / n
        else:
            result["rows"].append((name, n, 1e6 * seconds / n))
    calls = 200
    for name, seconds in interleaved_medians(single_jobs(scara, p, beta, model, data, chain, calls), repeats).items():
        result["single"][name] = 1e6 * seconds / (calls // 10 if name == "numeric recursion" else calls)
    return result


def chain_call(chain, one) -> np.ndarray:
    """One sample of the tests' numeric recursion."""
    import reference

    return reference.rnea_numeric(chain, None, *one)
