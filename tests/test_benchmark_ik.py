"""The inverse-kinematics benchmarks (benchmarks/ik_closed_form.py, benchmarks/ik_numeric.py's input)
time what they say: the closed-form bench's two sides find the same number of solutions on every
pose and the generated ones reproduce Pinocchio's poses; the numeric bench's random seeds are drawn
apart from the truth. Nothing here is timed."""
import sys

import numpy as np
import pytest
from paths import ROOT

sys.path.insert(0, str(ROOT / "benchmarks"))

import ik_closed_form
import ik_numeric


@pytest.mark.parametrize("name", ["puma560", *(pytest.param(n, marks=pytest.mark.slow) for n in ("ur5", "panda_free7"))])
def test_closed_form_bench_agrees_with_eaik_pose_by_pose(name):
    pytest.importorskip("eaik")
    row = ik_closed_form.bench(name, rows=60, reps=1, flags=["-O2"], seed=3)
    assert row["counts_agree_with_eaik"] == 1.0 and row["solutions_per_pose"] > 1.0, row
    assert row["worst_pose_error"] <= 1e-9, row


def test_numeric_bench_random_seeds_are_not_the_truth(tmp_path):
    sizes = ik_numeric.write_input(tmp_path / "near.txt", "puma560", 20)
    ik_numeric.write_input(tmp_path / "far.txt", "puma560", 20, random_seeds=True)
    near, far = ((tmp_path / f).read_text().splitlines()[-20:] for f in ("near.txt", "far.txt"))
    offsets = []
    for a, b in zip(near, far):
        x, y = np.array(a.split(), float), np.array(b.split(), float)
        assert np.array_equal(x[:16], y[:16])  # the same poses
        offsets.append(np.abs(x[16:] - y[16:]).max())
    assert sizes["nq"] == 6 and np.median(offsets) > 0.5
