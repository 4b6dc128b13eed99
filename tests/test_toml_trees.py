"""A kinematic tree from a TOML description (`parent` per link, derive.readers.toml) against
Pinocchio built from an equivalent URDF written here: a Y of three links (a revolute root carrying a
revolute and a prismatic branch; numbers, friction and armature off). Each DH row becomes a moving
URDF joint about z (Rz(theta at q = 0) Tz(d)) and a fixed joint to the DH frame (Tx(a) Rx(alpha)),
the inertia in the DH frame, so Pinocchio lumps it as the reader does. Then the refusals: an
unknown parent, a cycle, a parent after its child, a link out of depth-first order, a modified-DH
tree; each message names the file, the link and the field."""
import importlib.util

import numpy as np
import pinocchio as pin
import pytest
from test_trees import check_regressor, derivative_references, regressor_states

from derive import backends
from derive.app import Stages, derive_robot
from derive.model import ModelError
from derive.readers.toml import load

HEAD = '''name = "ytree"
parameters = ["g"]
gravity = [0, 0, "-g"]
friction = false
armature = false
'''
# (parent, joint, theta, d, a, alpha, m, com, inertia [Ixx, Ixy, Ixz, Iyy, Iyz, Izz]); q at theta (R) or d (P)
LINKS = (
    (0, "R", 0.0, 0.3, 0.1, np.pi / 2, 2.0, (0.02, -0.01, 0.05), (0.03, 0.001, 0.002, 0.04, 0.003, 0.05)),
    (1, "R", 0.2, 0.05, 0.4, 0.0, 1.5, (-0.2, 0.01, 0.0), (0.002, 0.0, 0.0001, 0.03, 0.0, 0.03)),
    (1, "P", 0.3, 0.0, 0.2, -np.pi / 2, 0.8, (0.01, 0.02, -0.1), (0.01, 0.0, 0.0, 0.01, 0.001, 0.004)),
)
RTOL = 1e-9


def toml_text(links=LINKS, extra="") -> str:
    """The description of `links` (each with its `parent`)."""
    out = [HEAD + extra]
    for parent, joint, theta, d, a, alpha, m, com, inertia in links:
        theta_text = f'"q + {theta!r}"' if joint == "R" else repr(theta)
        d_text = '"q"' if joint == "P" else repr(d)
        out.append(f"[[links]]\nparent = {parent!r}\njoint = \"{joint}\"\ntheta = {theta_text}\nd = {d_text}\n"
                   f"a = {a!r}\nalpha = {alpha!r}\nm = {m!r}\ncom = {list(com)}\ninertia = {list(inertia)}\n")
    return "\n".join(out)


def urdf_text(links=LINKS) -> str:
    """The same tree as a URDF: joint jI (about z of the parent's DH frame) to link sI, then a
    fixed joint to link dhI, the DH frame, which carries the inertia."""
    parts = ['<robot name="ytree"><link name="base"/>']
    for i, (parent, joint, theta, d, a, alpha, m, com, (ixx, ixy, ixz, iyy, iyz, izz)) in enumerate(links, 1):
        frame = "base" if parent == 0 else f"dh{parent}"
        kind = "revolute" if joint == "R" else "prismatic"  # bounded: one q each (a continuous joint has cos, sin)
        limit = '<limit lower="-4" upper="4" effort="1" velocity="1"/>'
        parts.append(
            f'<link name="s{i}"/><joint name="j{i}" type="{kind}"><parent link="{frame}"/><child link="s{i}"/>'
            f'<origin xyz="0 0 {d!r}" rpy="0 0 {theta!r}"/><axis xyz="0 0 1"/>{limit}</joint>'
            f'<link name="dh{i}"><inertial><origin xyz="{com[0]!r} {com[1]!r} {com[2]!r}"/><mass value="{m!r}"/>'
            f'<inertia ixx="{ixx!r}" ixy="{ixy!r}" ixz="{ixz!r}" iyy="{iyy!r}" iyz="{iyz!r}" izz="{izz!r}"/>'
            f'</inertial></link><joint name="f{i}" type="fixed"><parent link="s{i}"/><child link="dh{i}"/>'
            f'<origin xyz="{a!r} 0 0" rpy="{alpha!r} 0 0"/></joint>')
    parts.append("</robot>")
    return "".join(parts)


@pytest.fixture(scope="module")
def ytree(tmp_path_factory):
    """(description, generated Python module, Pinocchio's model of the equivalent URDF)."""
    folder = tmp_path_factory.mktemp("ytree")
    (folder / "ytree.toml").write_text(toml_text())
    (folder / "ytree.urdf").write_text(urdf_text())
    description = load(folder / "ytree.toml")
    files = derive_robot(description, Stages(False), (backends.PYTHON,))
    (text,) = (v for k, v in files.items() if k.endswith(".py"))
    (folder / "ytree.py").write_text(text)
    spec = importlib.util.spec_from_file_location("ytree", folder / "ytree.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return description, module, pin.buildModelFromUrdf(str(folder / "ytree.urdf"))


def test_parent_fields_make_a_tree_numbered_as_pinocchio_numbers_it(ytree):
    description, _, model = ytree
    assert description.robot.parents == (-1, 0, 0) and description.robot.is_tree
    assert list(model.names)[1:] == ["j1", "j2", "j3"] and list(model.parents)[1:] == [0, 1, 1]


def test_the_toml_trees_generated_python_matches_pinocchio(ytree):
    _, gen, model = ytree
    p = {name: 0.0 for name in gen.PARAM_NAMES}
    p["g"] = 9.81
    rng = np.random.default_rng(27)
    for _ in range(4):
        q, v, a = rng.uniform(-np.pi, np.pi, 3), rng.normal(size=3), rng.normal(size=3)
        q[2] = rng.uniform(-0.5, 0.5)
        data = model.createData()
        mass = pin.crba(model, data, q).copy()
        ref = {"tau": pin.rnea(model, data, q, v, a).copy(), "M": np.triu(mass) + np.triu(mass, 1).T,
               "g": pin.computeGeneralizedGravity(model, data, q).copy(),
               "com": pin.centerOfMass(model, model.createData(), q).copy()}
        derivatives = derivative_references(model, q, v, a)  # the prismatic branch's d tau / d q too
        ref.update(dtau_dq=derivatives["dtau_dq"], dtau_dqd=derivatives["dtau_dqd"])
        got = {"tau": gen.inverse_dynamics(q, v, a, p), "M": gen.mass_matrix(q, p), "g": gen.gravity(q, p),
               "com": gen.center_of_mass(q, p)}
        got["dtau_dq"], got["dtau_dqd"] = gen.inverse_dynamics_derivatives(q, v, a, p)
        for name, value in got.items():
            scale = max(1.0, float(np.max(np.abs(ref[name]))))
            np.testing.assert_allclose(np.asarray(value, float), ref[name], rtol=0, atol=RTOL * scale, err_msg=name)


def with_parents(*parents):
    return tuple((parent, *link[1:]) for parent, link in zip(parents, LINKS))


@pytest.mark.parametrize(("parents", "extra", "message"), [
    ((0, 5, 1), "", r"ytree\.toml: link 2\.parent: unknown parent 5 \(a link 1 to 3, or 0 for the base\)"),
    ((0, -1, 1), "", r"link 2\.parent: unknown parent -1"),
    ((0, "1", 1), "", r"link 2\.parent: unknown parent '1'"),
    ((0, 3, 2), "", r"ytree\.toml: link 2\.parent: the parents form a cycle \(2 -> 3 -> 2\)"),
    ((0, 2, 1), "", r"link 2\.parent: the parents form a cycle \(2 -> 2\)"),
    ((3, 0, 0), "", r"ytree\.toml: link 1\.parent: link 3 comes after its child link 1"),
    ((0, 0, 1), "", r"ytree\.toml: link 3\.parent: link 1's subtree ended before link 3; list the links depth first"),
    ((0, 1, 1), 'convention = "modified"\n', r"ytree\.toml: link 1\.parent: a tree takes standard DH rows"),
])
def test_bad_parents_are_refused_naming_the_file_link_and_field(tmp_path, parents, extra, message):
    path = tmp_path / "ytree.toml"
    text = toml_text(with_parents(*parents), extra)
    path.write_text(text)
    with pytest.raises(ModelError, match=message):
        load(path)


def test_the_toml_trees_regressor_spans_pinocchios(ytree):
    # a prismatic branch beside a revolute one: the tree's base regressor against computeJointTorqueRegressor
    _, gen, model = ytree
    p = {name: 0.0 for name in gen.PARAM_NAMES}
    p["g"] = 9.81
    check_regressor(gen, model, p, regressor_states(model, np.random.default_rng(31), gen.NB))
