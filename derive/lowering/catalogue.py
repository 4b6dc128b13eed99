"""The catalogue of generated functions: the one place to add an algorithm. Each entry is a
`FunctionSpec` with its inputs and any number of outputs, as sympy expressions from the recursion
run without normal forms (its structure is already a good evaluation order; expanding would
multiply the operation count), except for small kinematic results, whose normal forms are compact.
"""
from __future__ import annotations

import sympy as sp

from derive.algorithms import articulated, customized, derivatives, regressor, tree
from derive.algorithms.dynamics import raw_tau
from derive.algorithms.kinematics import arm_matrix, geometric_jacobian, link_transforms, origin
from derive.algorithms.placement import is_right_angled
from derive.algorithms.regressor import robot_base_parameters
from derive.ir import Argument, FunctionSpec, Output
from derive.model import Robot
from derive.simplification import normal_form

THOROUGH_JOINTS = 4  # up to this many joints, CSE also tries its slower 'basic' pre-optimizations

# Every function an algorithm module builds on the engine's chain, by name: builder(robot, chain) ->
# [(temporaries, outputs)], one candidate per variant; the lowering costs them. Each module keeps
# its own table (FUNCTIONS); this is their union.
ENGINE: dict = {**customized.FUNCTIONS, **derivatives.FUNCTIONS, **regressor.FUNCTIONS, **articulated.FUNCTIONS}
# A kinematic tree's (or a floating base's) functions, built by derive.algorithms.tree on its chain
TREE: dict = {**tree.FUNCTIONS, **derivatives.TREE_FUNCTIONS, **regressor.TREE_FUNCTIONS}
# Functions registered from outside the shipped modules (`register`): name -> spec(robot) -> FunctionSpec
EXTRA: dict = {}


def register(name: str, spec, build) -> None:
    """Add a generated function: `spec(robot)` gives its FunctionSpec (inputs, outputs with their
    shapes; values None) and `build(robot, chain)` its candidates [(temporaries, outputs)] on the
    engine's chain, as the shipped modules' FUNCTIONS tables do. Every backend prints it."""
    ENGINE[name] = build
    EXTRA[name] = spec


def expanded_pays(robot: Robot) -> bool:
    """Whether the expanded derivation (whole recursion trees, one CSE) is worth trying beside the
    customized recursion: on small chains with right angles only, where it is quick and sometimes
    cheaper (the SCARA). Elsewhere its cost in time grows exponentially, and so does its code."""
    if not robot.is_dh:  # generic joint origins (URDF): the expanded recursion takes DH rows only
        return False
    chain = customized.customizable_chain(robot)
    return chain is None or (robot.n <= THOROUGH_JOINTS and is_right_angled(chain))


def arguments(robot: Robot) -> dict:
    """The joint-vector arguments q, qd, qdd, tau of the generated functions, by name."""
    return {
        "q": Argument("q", robot.q, "joint positions (rad for revolute joints, m for prismatic)"),
        "qd": Argument("qd", robot.qd, "joint velocities (rad/s, m/s)"),
        "qdd": Argument("qdd", robot.qdd, "joint accelerations (rad/s^2, m/s^2)"),
        "tau": Argument("tau", articulated.tau_symbols(robot), "joint forces (N m, N)"),
    }


def wrists(robot: Robot) -> frozenset:
    """Links (0-based) whose frame origin coincides with the previous one (zero DH offset): their
    loads are cheaper in the previous frame (see `rnea`'s parent_frame)."""
    return frozenset(i for i, a in enumerate(link_transforms(robot))
                     if all(normal_form(x, robot) == 0 for x in origin(a)))


def tree_arguments(robot: Robot) -> dict:
    """The arguments q, qd, qdd of a tree's functions: the joint vectors on a fixed base; on a
    floating base Pinocchio's free-flyer configuration, velocity and acceleration before them."""
    if not robot.floating:
        return arguments(robot)
    position, velocity, acceleration = tree.base_symbols(robot)
    return {
        "q": Argument("q", position + robot.q, "configuration (NQ = 7 + joints): base position (m) and unit "
                      "quaternion (qx, qy, qz, qw; normalised by the caller) in the world, then the joint positions"),
        "qd": Argument("qd", velocity + robot.qd, "velocity v (NV = 6 + joints): the base's linear (m/s) and "
                       "angular (rad/s) velocity in the base frame, then the joint velocities", ("NV",)),
        "qdd": Argument("qdd", acceleration + robot.qdd, "acceleration, the derivative of qd (NV; the base's in the "
                        "base frame)", ("NV",)),
    }


def tree_specs(robot: Robot) -> tuple:
    """The generated functions of a kinematic tree (derive.algorithms.tree): inverse dynamics,
    mass matrix, nonlinear effects and gravity, numbered as Pinocchio numbers the joints (on a
    floating base the base's six velocity directions first, its generalized force a wrench in the
    base frame)."""
    a, nv = tree_arguments(robot), robot.nv
    dims = ("NV",) if robot.floating else ("NQ",)

    def vector(name, doc, inputs, output, doc_out):
        return FunctionSpec(name, doc, inputs, (Output(output, None, doc_out, dims, (nv, 1)),))

    square = ("NV", "NV") if robot.floating else ("NQ", "NQ")
    parents = ", ".join(str(p + 1) for p in robot.parents)
    return (
        vector("inverse_dynamics", "Generalized forces tau = M(q) qdd + c(q, qd) + g(q) + friction(qd). The joints in "
               f"Pinocchio's order, the parent of joint i (lambda(i), 1-based, 0 the base): ({parents}).",
               (a["q"], a["qd"], a["qdd"]), "tau", "generalized forces (N m, N; the base's force and moment first)"),
        FunctionSpec("mass_matrix", "Mass matrix M(q) by composite rigid bodies, armature included.", (a["q"],),
                     (Output("M", None, f"{nv}x{nv} symmetric, row-major", square, (nv, nv)),)),
        vector("nonlinear_effects", "Bias forces h = c(q, qd) + g(q) + friction(qd) = tau at qdd = 0.",
               (a["q"], a["qd"]), "h", "N m, N"),
        vector("gravity", "Gravity forces g(q) = tau(q, 0, 0) without friction.", (a["q"],), "tau_g", "N m, N"),
    ) + tree_derivative_specs(robot) + (frame_specs(robot) if robot.frames else ()) + center_of_mass_specs(robot) + (
        (centroidal_spec(robot),) if robot.floating else ()) + identification_specs(robot)


# Pinocchio's computeRNEADerivatives on a free-flyer: q moves along its tangent space, not its NQ entries
TANGENT = ("On the floating base, d tau / d q is taken as Pinocchio's computeRNEADerivatives takes it, along the "
           "configuration's tangent space (NV directions, not q's NQ entries): column j < 6 is the derivative along "
           "delta_j of q + delta = (p + R dp, quat * (dw / 2, 1)) to first order (pin.integrate), delta = (dp, dw) "
           "in the base frame and R the base's rotation; the joints' columns are d tau / d q_j.")


def tree_derivative_specs(robot: Robot) -> tuple:
    """A tree's inverse dynamics derivatives, as the chain's (derive.algorithms.derivatives builds
    them, TREE), NV x NV; on a floating base with respect to q's tangent space (TANGENT)."""
    a, nv = tree_arguments(robot), robot.nv
    dims = ("NV", "NV") if robot.floating else ("NQ", "NQ")
    square = f"{nv}x{nv}, row-major, [i, j] = d tau_i / d "
    tangent = " " + TANGENT if robot.floating else ""
    outputs = (Output("dtau_dq", None, square + ("delta_j" if robot.floating else "q_j"), dims, (nv, nv)),
               Output("dtau_dqd", None, square + "qd_j", dims, (nv, nv)))
    tau = Output("tau", None, "generalized forces (N m, N; the base's force and moment first)", dims[:1], (nv, 1))
    inputs = (a["q"], a["qd"], a["qdd"])
    return (
        FunctionSpec("inverse_dynamics_derivatives", "Partial derivatives of inverse_dynamics with respect to q and "
                     "qd (d tau / d qdd is M), as Pinocchio's computeRNEADerivatives. Coulomb friction's derivative "
                     "at qd_j = 0 is taken as 0." + tangent, inputs, outputs),
        FunctionSpec("inverse_dynamics_and_derivatives", "inverse_dynamics and inverse_dynamics_derivatives in one "
                     "program, which shares the recursion's intermediates." + tangent, inputs, (tau, *outputs)),
    )


def center_of_mass_specs(robot: Robot) -> tuple:
    """The centre of mass of a tree and its Jacobian, as Pinocchio's centerOfMass and
    jacobianCenterOfMass give them (a fixed base's own body left out, a floating base's in)."""
    a, nv = tree_arguments(robot), robot.nv
    velocity = "NV" if robot.nv != robot.nq else "NQ"
    world = "in the world (the base link's frame on a fixed base)"
    return (
        FunctionSpec("center_of_mass", f"Centre of mass of the moving bodies {world}, as Pinocchio's centerOfMass.",
                     (a["q"],), (Output("com", None, "m", (3,), (3, 1)),)),
        FunctionSpec("center_of_mass_jacobian", "Jacobian of the centre of mass's velocity "
                     f"{world}, as Pinocchio's jacobianCenterOfMass.", (a["q"],),
                     (Output("J_com", None, f"3x{nv}, row-major, column j for qd_j", (3, velocity), (3, nv)),)),
    )


def centroidal_spec(robot: Robot) -> FunctionSpec:
    """The centroidal momentum matrix of a floating base, as Pinocchio's computeCentroidalMap."""
    a, nv = tree_arguments(robot), robot.nv
    return FunctionSpec(
        "centroidal_map", "Centroidal momentum matrix A_g(q), as Pinocchio's computeCentroidalMap: h_g = A_g qd is "
        "the momentum of the whole robot (base included), its linear momentum (kg m/s) in rows 0-2 and its angular "
        "momentum about the centre of mass (kg m^2/s) in rows 3-5, both in the world's axes; rows 0-2 are the total "
        "mass times center_of_mass_jacobian.", (a["q"],),
        (Output("A_g", None, f"6x{nv}, row-major: rows [px, py, pz, Lx, Ly, Lz], column j for qd_j", (6, "NV"),
                (6, nv)),))


def frame_specs(robot: Robot) -> tuple:
    """The poses and Jacobians of a tree's named frames (robot.frames; FRAME_NAMES in the code), as
    Pinocchio's updateFramePlacements and getFrameJacobian give them."""
    a, nf, nv = tree_arguments(robot), len(robot.frames), robot.nv
    velocity = "NV" if robot.nv != robot.nq else "NQ"  # the header defines NV only where it differs
    world = "the world (the base link's frame on a fixed base)"
    jacobian = f"NF x 6 x {velocity} ({nf}x6x{nv}), row-major: frame k's rows [vx, vy, vz, wx, wy, wz], column j for qd_j"
    return (
        FunctionSpec("frame_placements", f"Poses of the named frames in {world}, as Pinocchio's data.oMf after "
                     "updateFramePlacements.", (a["q"],),
                     (Output("T", None, f"NF x 4 x 4 ({nf}x4x4) homogeneous transforms, row-major", ("NF", 4, 4),
                             (4 * nf, 4)),)),
        FunctionSpec("frame_jacobians", "Jacobians of the named frames: the velocity of the frame's origin and its "
                     "angular velocity, as Pinocchio's getFrameJacobian after computeJointJacobians, in its LOCAL "
                     f"(the frame's axes) and LOCAL_WORLD_ALIGNED (the axes of {world}) conventions.", (a["q"],),
                     (Output("J_local", None, "LOCAL; " + jacobian, ("NF", 6, velocity), (6 * nf, nv)),
                      Output("J_world", None, "LOCAL_WORLD_ALIGNED; " + jacobian, ("NF", 6, velocity),
                             (6 * nf, nv)))),
    )


def function_specs(robot: Robot) -> tuple:
    """The generated functions of the contract (and a few more) for `robot`."""
    if robot.is_tree:
        return tree_specs(robot)
    a = arguments(robot)
    n = robot.n
    zeros = [0] * n
    wrist = wrists(robot) if expanded_pays(robot) else frozenset()

    def dynamic(name, doc, inputs, output, doc_out, build):
        # the recursion with wrists in their parent frame, and without: cse_program keeps the cheaper
        dims, shape = (("NQ", "NQ"), (n, n)) if name == "mass_matrix" else (("NQ",), (n, 1))
        if not expanded_pays(robot):  # only the customized recursion builds these (ENGINE)
            return FunctionSpec(name, doc, inputs, (Output(output, None, doc_out, dims, shape),))
        variants = [(Output(output, build(lambda pf=pf, **kw: raw_tau(robot, parent_frame=pf, **kw)),
                            doc_out, dims),)
                    for pf in ((wrist, frozenset()) if wrist else (frozenset(),))]
        return FunctionSpec(name, doc, inputs, variants[0], alternatives=tuple(variants[1:]))
    expanded = expanded_pays(robot)  # else the values come from ENGINE's builders alone
    return (
        FunctionSpec("forward_kinematics", "Arm matrix T = A_1 ... A_n: tool pose in the base frame.", (a["q"],),
                     (Output("T", arm_matrix(robot) if expanded else None, "4x4 homogeneous transform, row-major",
                             (4, 4), (4, 4)),)),
        FunctionSpec("jacobian", "Geometric Jacobian of the tool-frame origin in the base frame.", (a["q"],),
                     (Output("J", geometric_jacobian(robot) if expanded else None,
                             f"6x{n}: rows vx, vy, vz, wx, wy, wz; row-major", (6, "NQ"), (6, n)),)),
        dynamic("inverse_dynamics", "Joint forces tau = M(q) qdd + c(q, qd) + g(q) + friction(qd).",
                (a["q"], a["qd"], a["qdd"]), "tau", "generalized forces (N m, N)", lambda rec: rec()),
        dynamic("mass_matrix", "Joint-space mass matrix M(q), armature included.", (a["q"],), "M",
                f"{n}x{n} symmetric, row-major", lambda rec: _mass_matrix_by_columns(robot, rec)),
        dynamic("nonlinear_effects", "Bias forces h = c(q, qd) + g(q) + friction(qd) = tau at qdd = 0.",
                (a["q"], a["qd"]), "h", "N m, N", lambda rec: rec(qdd=zeros)),
        dynamic("gravity", "Gravity forces g(q) = tau(q, 0, 0) without friction.", (a["q"],), "tau_g", "N m, N",
                lambda rec: rec(qd=zeros, qdd=zeros, friction=False)),
    ) + ((*derivative_specs(robot), *forward_dynamics_specs(robot), *identification_specs(robot),
          *(spec(robot) for spec in EXTRA.values()))
         if customized.customizable_chain(robot) is not None else ())


# a floating base's regressor: its rows and the base body's standard parameters (derive.algorithms.regressor)
FLOATING_REGRESSOR = (" The base's wrench (force, moment in the base frame) is rows 0-5; the base body's standard "
                      "parameters M0, MX0, ..., ZZ0 are in the base frame about its origin (Khalil's link 0).")


def identification_specs(robot: Robot) -> tuple:
    """The base regressor and the base parameters (derive.algorithms.regressor and base_parameters):
    tau = regressor(q, qd, qdd) base_parameters(p), for every parameter value. A tree's has NV rows
    (a floating base's wrench first) and its base parameters are numeric (`tree_base_parameters`)."""
    a, n = (tree_arguments(robot), robot.nv) if robot.is_tree else (arguments(robot), robot.n)
    base = robot_base_parameters(robot)
    if base is None:  # float rotations with symbolic lengths: no base parameters, so no regressor
        return ()
    return (
        FunctionSpec("regressor", "Base regressor Y_b(q, qd, qdd): tau = Y_b base_parameters(p); of p it reads only "
                     "the geometric and gravity entries." + (FLOATING_REGRESSOR if robot.floating else ""),
                     (a["q"], a["qd"], a["qdd"]),
                     (Output("Y", None, f"{n}x{base.nb}, row-major, column k for base parameter k",
                             ("NV" if robot.floating else "NQ", "NB"),
                             (n, base.nb)),)),
        FunctionSpec("base_parameters", "The minimal identifiable combinations beta of the standard parameters "
                     "(BASE_PARAM_NAMES), from the parameter vector.", (),
                     (Output("base", sp.Matrix(base.in_robot_parameters(robot)), f"{base.nb} base parameters", ("NB",)),)),
    )


def derivative_specs(robot: Robot) -> tuple:
    """The derivatives and energies (derive.algorithms.derivatives builds their values, ENGINE)."""
    a, n = arguments(robot), robot.n
    square = f"{n}x{n}, row-major, [i, j] = d tau_i / d x_j"

    def matrix(name, doc):
        return Output(name, None, doc, ("NQ", "NQ"), (n, n))

    def scalar(name, doc):
        return Output(name, None, doc, (), (1, 1))

    return (
        FunctionSpec("inverse_dynamics_derivatives", "Partial derivatives of inverse_dynamics with respect to q and "
                     "qd (d tau / d qdd is M). Coulomb friction's derivative at qd_j = 0 is taken as 0.",
                     (a["q"], a["qd"], a["qdd"]), (matrix("dtau_dq", square.replace("x_j", "q_j")),
                                                   matrix("dtau_dqd", square.replace("x_j", "qd_j")))),
        FunctionSpec("inverse_dynamics_and_derivatives", "inverse_dynamics and inverse_dynamics_derivatives in one "
                     "program, which shares the recursion's intermediates.", (a["q"], a["qd"], a["qdd"]),
                     (Output("tau", None, "generalized forces (N m, N)", ("NQ",), (n, 1)),
                      matrix("dtau_dq", square.replace("x_j", "q_j")), matrix("dtau_dqd", square.replace("x_j", "qd_j")))),
        FunctionSpec("coriolis_matrix", "Coriolis matrix C(q, qd) of Christoffel symbols: c = C qd and dM/dt - 2C is "
                     "skew-symmetric.", (a["q"], a["qd"]), (matrix("C", f"{n}x{n}, row-major"),)),
        FunctionSpec("kinetic_energy", "Kinetic energy T = qd^T M qd / 2 (armature included).", (a["q"], a["qd"]),
                     (scalar("kinetic", "J"),)),
        FunctionSpec("potential_energy", "Potential energy of gravity, zero at q = 0.", (a["q"],),
                     (scalar("potential", "J"),)),
    )


def forward_dynamics_specs(robot: Robot) -> tuple:
    """The kernels of forward dynamics, M^-1 and the derivatives of forward dynamics
    (derive.algorithms.articulated builds their values, ENGINE): internal, each with the pivots D of
    M = L^T D L as its last output, which the templates' public functions check before they write."""
    a, n = arguments(robot), robot.n
    dynamics = (a["q"], a["qd"], a["tau"])

    def matrix(name, doc):
        return Output(name, None, f"{n}x{n}, row-major, {doc}", ("NQ", "NQ"), (n, n))

    pivots = Output(articulated.PIVOTS, None, "pivots of M = L^T D L, from the tool inwards", ("NQ",), (n, 1))
    inverse = matrix("minv", "M^-1 = d qdd / d tau")
    return (
        FunctionSpec("forward_dynamics", "Joint accelerations qdd = M(q)^-1 (tau - h(q, qd)) and the pivots of M.",
                     dynamics, (Output("qdd", None, "joint accelerations (rad/s^2, m/s^2)", ("NQ",), (n, 1)), pivots),
                     internal=True),
        FunctionSpec("mass_matrix_inverse", "M(q)^-1 and the pivots of M.", (a["q"],), (inverse, pivots), internal=True),
        FunctionSpec("forward_dynamics_derivatives", "Derivatives of forward dynamics, -M^-1 dtau/dq and -M^-1 dtau/dqd "
                     "at qdd = forward_dynamics, M^-1 and the pivots of M.", dynamics,
                     (matrix("dqdd_dq", "[i, j] = d qdd_i / d q_j"), matrix("dqdd_dqd", "[i, j] = d qdd_i / d qd_j"),
                      inverse, pivots), internal=True),
    )


def _mass_matrix_by_columns(robot: Robot, recursion) -> sp.Matrix:
    # column j is the recursion at rest with qdd = e_j and no gravity (the armature enters through
    # the friction-and-armature term); the upper triangle mirrors the lower one, which is cheaper
    # to evaluate than the expanded closed form
    n = robot.n
    columns = [recursion(qd=[0] * n, qdd=[int(k == j) for k in range(n)], gravity=False) for j in range(n)]
    return sp.Matrix(n, n, lambda i, j: columns[min(i, j)][max(i, j)])
