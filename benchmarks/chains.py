"""Synthetic serial chains for the scaling table: robot descriptions (the TOML data model, as a
dict) of n revolute joints with right-angle twists, or with calibrated ones (random twists,
joint offsets and lengths, as a calibration would leave them), numeric or symbolic inertia."""
from __future__ import annotations

import random


def _number(x: float) -> str:
    return repr(round(x, 6))


def chain_description(n: int, twists: str = "right", inertia: str = "numeric", seed: int = 0,
                      prismatic: tuple = ()) -> dict:
    """A description dict for `derive.readers.toml.parse`: `twists` 'right' (alpha alternating
    pi/2, -pi/2, 0, d and a round) or 'random' (alpha = pi/2 + small error or random, theta
    offsets, a and d random); `inertia` 'numeric' (a random physical body per link) or
    'symbolic' (the contract's m_i, cx_i, ... parameters); joints in `prismatic` (0-based) slide."""
    rng = random.Random(seed)
    links = []
    for i in range(n):
        joint = "P" if i in prismatic else "R"
        if twists == "right":
            alpha, offset = ("pi/2", "-pi/2", "0")[i % 3], "0"
            a, d = (0.3 if i % 3 == 2 else 0.0), (0.2 if i % 3 == 0 else 0.0)
        else:
            alpha = f"pi/2 + {_number(rng.uniform(-0.002, 0.002))}" if i % 2 else _number(rng.uniform(-3, 3))
            offset = _number(rng.uniform(-0.01, 0.01))
            a, d = rng.uniform(0.0, 0.4), rng.uniform(0.0, 0.3)
        row: dict[str, object] = {"joint": joint, "alpha": alpha, "a": _number(a)}
        if joint == "R":
            row.update(theta=f"q + {offset}", d=_number(d))
        else:
            row.update(theta=offset, d=f"q + {_number(d)}")
        if inertia == "numeric":
            m = rng.uniform(0.5, 5.0)
            ixx, iyy = rng.uniform(0.01, 0.1), rng.uniform(0.01, 0.1)
            izz = rng.uniform(abs(ixx - iyy) + 0.001, ixx + iyy - 0.001)
            row.update(m=_number(m), com=[_number(rng.uniform(-0.1, 0.1)) for _ in range(3)],
                       inertia=[_number(ixx), 0, 0, _number(iyy), 0, _number(izz)], Ia=_number(rng.uniform(0.01, 0.1)))
        links.append(row)
    return {"name": f"chain{n}_{twists}_{inertia}", "parameters": ["g"], "gravity": [0, 0, "-g"], "links": links}
