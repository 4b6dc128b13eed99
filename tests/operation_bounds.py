"""Machine-independent bounds on a derivation's size, for the tests that guard against a return of the
exponential stages (a wall-clock bound fails on a busy machine and says nothing on a fast one).

The bounds come from textbook operation counts of algorithms that never simplify anything, so any
derivation that is linear in the joints stays under them, and an expanded closed form (whose terms
double with each joint) does not.
"""
import sys

from derive.lowering import expanded_pays
from derive.simplification import operation_counts


def textbook_inverse_dynamics_multiplications(n: int) -> int:
    """Multiplications of the recursive Newton-Euler algorithm with 3x3 rotation matrices for any
    n-joint arm, 150 n - 48 (Hollerbach 1980, IEEE Trans. SMC 10(11), Table I), plus three per joint
    for the joint's own terms that it leaves out: fv qd, fc sign(qd) and Ia qdd."""
    return 150 * n - 48 + 3 * n


def forward_mode_multiplications(program: int, directions: int) -> int:
    """Multiplications of a program and its derivative in `directions` directions by forward-mode
    differentiation: each product u v carries u' v + u v' per direction (at most three products per
    product and direction, the value included), sines and cosines one product each."""
    return 3 * program * (directions + 1)


def description_multiplications(robot) -> int:
    """Multiplications of the description's own expressions (a DH entry or a mass written as a product of
    parameters, the gravity vector): the program evaluates them besides the recursion."""
    fields = [getattr(link, f) for link in robot.links for f in ("theta", "d", "a", "alpha", "m", "fv", "fc", "Ia")]
    fields += [x for link in robot.links for x in (*link.com, *link.inertia)]
    return operation_counts([x for x in (*fields, *robot.gravity) if x is not None])["mul"]


def assert_linear_size(robot, counts: dict, expanded: bool = False) -> None:
    """The programs derived for `robot` are no larger than the textbook algorithms' (`counts`: the
    stages.counts of its derivation) and, unless `expanded`, no expanded stage ran (the customized
    recursion alone, as on every chain beyond specs.expanded_pays' small right-angled ones)."""
    n, name = robot.n, robot.name
    assert expanded or not expanded_pays(robot), f"{name}: the expanded derivation would run ({n} joints)"
    rnea = textbook_inverse_dynamics_multiplications(n) + description_multiplications(robot)
    mul = counts[f"{name}_inverse_dynamics"]["mul"]
    assert mul <= rnea, f"{name}_inverse_dynamics: {mul} multiplications, the textbook recursion {rnea}"
    derivatives = counts.get(f"{name}_inverse_dynamics_derivatives")
    if derivatives is not None:
        bound = forward_mode_multiplications(rnea, 2 * n)
        assert derivatives["mul"] <= bound, f"{name}_inverse_dynamics_derivatives: {derivatives['mul']} > {bound}"


def python_calls(fn) -> int:
    """The number of Python function calls fn() makes (a step count, the same on any machine); fn runs
    once before, unprofiled, so that first-time imports and caches are not counted; an exception of
    fn is not counted as a failure (the caller checks what fn raises)."""
    def run():
        try:
            fn()
        except Exception:  # noqa: BLE001  (the refusals under test raise)
            pass
    run()
    calls = 0

    def profile(frame, event, arg):
        nonlocal calls
        calls += event == "call"
    previous = sys.getprofile()
    sys.setprofile(profile)
    try:
        run()
    finally:
        sys.setprofile(previous)
    return calls
