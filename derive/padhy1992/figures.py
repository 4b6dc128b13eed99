"""The paper's Fig. 2, "Torque variations with time", recomputed with the generated numpy module.

The torques come from `generated/python/scara.py`, loaded as a user would load it (never re-derived
here), so the figure shows what the generated code computes. The PNG is deterministic byte for byte:
the Agg renderer, matplotlib's default style, a fixed size and dpi, and no software or date metadata.

The example (the paper's section 4): l1 = 0.35 m, l2 = 0.3 m, both links start at 0 rad at rest and
accelerate at 1 rad/s^2, so theta1 = theta2 = t^2 / 2. The paper lists four links but three masses
(10 kg, 5 kg and 0.5 kg); `MASS_READINGS` holds the two plausible readings, `FIG2_READING` the one
drawn (notebooks/03_fig2.ipynb shows how little the other one changes).
"""
from __future__ import annotations

import importlib.util
import io
import types
from pathlib import Path

import matplotlib.style
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

ROOT = Path(__file__).resolve().parents[2]
GENERATED_PYTHON = ROOT / "generated" / "python" / "scara.py"

FIG2_LENGTHS = (0.35, 0.3)  # l1, l2 (m)
# l3 and d2 are not given by the paper; they do not enter Gamma1, Gamma2 (the notebook checks it).
FIG2_L3, FIG2_D2 = 0.2, 0.1  # m
FIG2_ACCELERATION = 1.0  # rad/s^2, of links 1 and 2
FIG2_SPAN = (0.0, 5.0)  # s: long enough for theta2 = t^2/2 to turn about twice
FIG2_SAMPLES = 1001
# (m1, m2, m3, m4) in kg. The paper's m_eff = m3 + m4 is all that matters for links 3 and 4.
MASS_READINGS = {
    "m3 = m4 = 0.5 kg": (10.0, 5.0, 0.5, 0.5),  # the last value for each of the two small links
    "m3 + m4 = 0.5 kg": (10.0, 5.0, 0.5, 0.0),  # links 3 and 4 lumped, 0.5 kg together
}
FIG2_READING = "m3 = m4 = 0.5 kg"  # as the README and generated/c/example.c use it

SIZE_INCHES, DPI = (7.5, 4.5), 120
COLOURS = ("tab:blue", "tab:red")


def generated_module(source: str | None = None) -> types.ModuleType:
    """The generated numpy module: from `source` when given (a fresh derivation not yet written to
    disk), else from generated/python/scara.py in this repository."""
    if source is not None:
        module = types.ModuleType("scara_generated")
        # our own generated text, run as the module it will be once written
        exec(compile(source, str(GENERATED_PYTHON), "exec"), module.__dict__)  # noqa: S102
        return module
    spec = importlib.util.spec_from_file_location("scara_generated", GENERATED_PYTHON)
    if spec is None or spec.loader is None:
        raise ImportError(f"cannot import {spec and spec.origin} as a module")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def fig2_parameters(scara, masses=MASS_READINGS[FIG2_READING], l3=FIG2_L3, d2=FIG2_D2) -> dict:
    """The generated `paper_params` for the Fig. 2 example with masses (m1, m2, m3, m4)."""
    return scara.paper_params(*FIG2_LENGTHS, l3, d2, *masses)


def fig2_time(samples: int = FIG2_SAMPLES) -> np.ndarray:
    """The sample times of Fig. 2 (s)."""
    return np.linspace(*FIG2_SPAN, samples)


def fig2_motion(t) -> tuple:
    """(q, qd, qdd), each (len(t), 4): links 1 and 2 start at rest at 0 rad and accelerate at
    FIG2_ACCELERATION; the prismatic joint and the wrist stay at rest at 0."""
    t = np.asarray(t, float)
    a = FIG2_ACCELERATION
    revolute = np.array([1.0, 1.0, 0.0, 0.0])
    q = np.outer(a * t ** 2 / 2, revolute)
    qd = np.outer(a * t, revolute)
    qdd = np.outer(np.full_like(t, a), revolute)
    return q, qd, qdd


def fig2_torques(scara, masses=MASS_READINGS[FIG2_READING], t=None, **lengths) -> tuple:
    """(t, tau): sample times and the generated inverse dynamics along the Fig. 2 motion,
    tau of shape (len(t), 4) = (Gamma1, Gamma2, tau3, Gamma4)."""
    t = fig2_time() if t is None else np.asarray(t, float)
    tau = scara.inverse_dynamics(*fig2_motion(t), fig2_parameters(scara, masses, **lengths))
    return t, tau


def plot_fig2(ax, t, tau, suffix: str = "", **style) -> None:
    """Draw Gamma1(t) and Gamma2(t) on `ax`; `suffix` goes into the legend, `style` to plot()."""
    for k, colour in enumerate(COLOURS):
        ax.plot(t, tau[:, k], color=colour, label=rf"$\Gamma_{k + 1}$ (joint {k + 1}){suffix}", **style)


def _decorate(ax, reading: str) -> None:
    l1, l2 = FIG2_LENGTHS
    ax.axhline(0.0, color="0.6", linewidth=0.8)
    ax.set_xlim(*FIG2_SPAN)
    ax.set_xlabel("time $t$ (s)")
    ax.set_ylabel("joint torque (N m)")
    ax.set_title("Torque variations with time (Padhy 1992, Fig. 2, recomputed)")
    ax.text(0.02, 0.03, rf"$l_1$ = {l1} m, $l_2$ = {l2} m, $m_1$ = 10 kg, $m_2$ = 5 kg, {reading}" "\n"
            r"$\theta_1(0) = \theta_2(0) = 0$, at rest, $\ddot\theta_1 = \ddot\theta_2$ = 1 rad/s$^2$",
            transform=ax.transAxes, fontsize=8, va="bottom")
    ax.legend(loc="upper left")
    ax.grid(True, linewidth=0.4, alpha=0.5)


def fig2_figure(scara=None):
    """Fig. 2 as a matplotlib Figure (Agg canvas, no pyplot state), under FIG2_READING."""
    scara = scara or generated_module()
    t, tau = fig2_torques(scara)
    fig = Figure(figsize=SIZE_INCHES, dpi=DPI, layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    plot_fig2(ax, t, tau, linewidth=1.6)
    _decorate(ax, FIG2_READING.replace("m3", "$m_3$").replace("m4", "$m_4$"))
    return fig


def fig2_png(scara_source: str | None = None) -> bytes:
    """The PNG bytes of Fig. 2 (generated/figures/fig2_torques.png), identical on every call.
    `scara_source` is the text of the generated numpy module (default: the file on disk)."""
    with matplotlib.style.context("default"):
        fig = fig2_figure(generated_module(scara_source))
        buffer = io.BytesIO()
        fig.savefig(buffer, format="png", dpi=DPI, metadata={"Software": None})
    return buffer.getvalue()
