"""A 7-joint arm as a calibration leaves it (twists pi/2 + 0.0012, joint offsets -0.0427, numeric
inertia) derived end to end like any description file: by the customized recursion alone, its programs within
the textbook algorithms' operation counts (no wall-clock budget: `make bench` times it), its
generated C and Python agreeing with Pinocchio built from the same description, and its document
(link transforms and the table of generated functions, not the expanded arm matrix) building with
pdflatex to a clean log."""
import numpy as np
import pytest
from derivations import write_outputs
from generated_code import import_module_from
from operation_bounds import assert_linear_size
from test_document import assert_clean, pdflatex_log
from test_robots import RTOL, compare_with_pinocchio, compile_shared

from derive.app import arm_matrix_pays
from derive.readers.toml import load

pytestmark = [pytest.mark.slow, pytest.mark.xdist_group("arm7")]  # the three tests share one derivation

# (d, a, m, com, diagonal of the inertia about the centre of mass) of each link
_LINKS = ((0.1608, 0.1097, 1.9572, (-0.0884, 0.0015, -0.0925), (0.0236, 0.0686, 0.0493)),
          (0.2481, 0.0371, 3.1411, (0.0452, -0.0313, 0.0107), (0.0612, 0.0441, 0.0805)),
          (0.2575, 0.0887, 0.8243, (0.0121, 0.0734, -0.0408), (0.0154, 0.0297, 0.0372)),
          (0.1117, 0.1643, 2.4706, (-0.0266, -0.0052, 0.0611), (0.0873, 0.0259, 0.0705)),
          (0.0402, 0.2154, 4.0123, (0.0748, 0.0333, -0.0019), (0.0338, 0.0912, 0.0791)),
          (0.2931, 0.0055, 1.3377, (-0.0587, 0.0902, 0.0264), (0.0481, 0.0162, 0.0398)),
          (0.0876, 0.0, 0.6021, (0.0, 0.0, 0.0413), (0.0122, 0.0122, 0.0104)))


def _description() -> str:
    lines = ['name = "arm7"', 'title = "A calibrated 7-joint arm"', 'parameters = ["g"]', 'gravity = [0, 0, "-g"]']
    for i, (d, a, m, com, (ixx, iyy, izz)) in enumerate(_LINKS):
        alpha = "0.0005" if i == 6 else ("pi/2 + 0.0012" if i % 2 == 0 else "-pi/2 - 0.0008")
        theta = "q - 0.0427" if i % 2 else "q + 0.0131"
        lines += ["", "[[links]]", 'joint = "R"', f'theta = "{theta}"', f"d = {d}", f"a = {a}", f'alpha = "{alpha}"',
                  f"m = {m}", f"com = [{', '.join(map(str, com))}]", f"inertia = [{ixx}, 0, 0, {iyy}, 0, {izz}]"]
    return "\n".join(lines) + "\n"


def description_file(folder):
    """The arm's description written to folder/arm7.toml; its path."""
    path = folder / "arm7.toml"
    path.write_text(_description())
    return path


@pytest.fixture(scope="module")
def arm7(tmp_path_factory, derivations):
    """(robot, output folder, stages.counts) of the arm derived by derive_all (once per test run), its
    files written out."""
    root = tmp_path_factory.mktemp("arm7")
    path = description_file(root)
    run, stages = derivations.derive(path)
    write_outputs(run.outputs["arm7"], root / "out")
    return load(path).robot, root / "out", stages.counts


def test_the_calibrated_arm_derives_by_the_customized_recursion(arm7):
    # issue 14's target is 15 s end to end (make bench measures it); what made it miss was the
    # expanded stages (over 300 s): the arm matrix's product and the expanded recursion, whose terms
    # double with each joint. Neither runs, and no program outgrows the textbook recursion's count.
    robot, out, counts = arm7
    assert not arm_matrix_pays(robot)
    assert_linear_size(robot, counts)
    assert all((out / rel).is_file() for rel in ("c/arm7.c", "c/arm7.h", "python/arm7.py", "latex/arm7.tex"))


def test_the_calibrated_arm_matches_pinocchio(arm7, tmp_path):
    robot, out, _ = arm7
    py = import_module_from(out / "python" / "arm7.py", "arm7_generated")
    lib = compile_shared(out / "c" / "arm7.c", tmp_path)
    worst = compare_with_pinocchio(robot, py, lib, np.random.default_rng(7), parameter_sets=2, states=10)
    assert max(worst.values()) < RTOL, worst


def test_the_calibrated_arms_document_builds_clean(arm7, tmp_path):
    _, out, _ = arm7
    tex = (out / "latex" / "arm7.tex").read_text()
    assert r"\section{Generated functions}" in tex and r"\texttt{arm7\_inverse\_dynamics}" in tex
    assert "T = A_{7}^{0}" not in tex and r"A_{7}^{6}" in tex  # the link transforms, not their product
    assert_clean(pdflatex_log(out / "latex" / "arm7.tex", tmp_path), "arm7")
