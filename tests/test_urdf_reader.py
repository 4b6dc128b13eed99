"""derive.readers.urdf: the refusals (one per way a URDF can be wrong or hostile), the chains read from
example-robot-data's URDFs, and their placements and lumped inertias against Pinocchio's reading
of the same files (forward kinematics at random configurations, mass, lever and inertia)."""
import importlib.metadata
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from derive.model import PRISMATIC, REVOLUTE, ModelError
from derive.readers import urdf
from derive.readers.urdf import MAX_URDF_BYTES, load_urdf

pin = pytest.importorskip("pinocchio")


def _robots() -> Path:
    try:
        found = importlib.metadata.distribution("example-robot-data").locate_file(
            "cmeel.prefix/share/example-robot-data/robots")
    except importlib.metadata.PackageNotFoundError:
        pytest.skip("example-robot-data is not installed")
    return Path(str(found))


HERE = Path(__file__).resolve().parent
ROBOTS = {
    "branched": (str(HERE / "urdf" / "branched.urdf"), ("finger_joint",)),
    "ur5": ("ur_description/urdf/ur5_robot.urdf", ()),
    "ur10": ("ur_description/urdf/ur10_robot.urdf", ()),
    "xarm7": ("xarm_description/urdf/xarm7.urdf", ()),
    "z1": ("z1_description/urdf/z1.urdf", ()),
    "so100": ("so_arm_description/urdf/so100.urdf", ()),
    "kinova": ("kinova_description/robots/kinova.urdf", ()),
    "double_pendulum": ("double_pendulum_description/urdf/double_pendulum.urdf", ()),
    "panda": ("panda_description/urdf/panda.urdf", ("panda_finger_joint1", "panda_finger_joint2")),
}


def robot_file(key: str) -> Path:
    path = Path(ROBOTS[key][0]) if key == "branched" else _robots() / ROBOTS[key][0]
    if not path.is_file():
        pytest.skip(f"{path} is missing")
    return path


# ---------------------------------------------------------------------------- small URDFs

INERTIA = 'ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"'


def link(name, mass="1", inertia=INERTIA, origin=""):
    return (f'<link name="{name}"><inertial>{origin}<mass value="{mass}"/><inertia {inertia}/></inertial>'
            f'</link>')


def joint(name, kind, parent, child, extra='<origin xyz="0 0 0.5" rpy="0 0 0"/><axis xyz="0 0 1"/>'):
    return f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>{extra}</joint>'


def document(*parts, name="test_arm"):
    return '<?xml version="1.0"?>\n<robot name="' + name + '">\n' + "\n".join(parts) + "\n</robot>\n"


ARM = (link("base"), link("l1"), link("l2"), joint("j1", "revolute", "base", "l1"), joint("j2", "revolute", "l1", "l2"))


def write(tmp_path, text, name="robot.urdf") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def refused(tmp_path, text, *fragments, **options) -> str:
    path = write(tmp_path, text)
    with pytest.raises(ModelError) as info:
        load_urdf(path, **options)
    message = str(info.value)
    assert message.startswith(str(path)), message
    for fragment in fragments:
        assert fragment in message, message
    return message


def test_a_small_arm_reads(tmp_path):
    d = load_urdf(write(tmp_path, document(*ARM)))
    r = d.robot
    assert (r.name, d.title, d.convention, r.n, r.base_frame, r.tool_frame) == ("test_arm", "test_arm", "urdf", 2,
                                                                                  "base", "l2")
    assert [p.name for p in r.parameters] == ["g", "fv1", "fc1", "Ia1", "fv2", "fc2", "Ia2"]
    assert r.gravity == (0, 0, -sp.Symbol("g", real=True))
    assert r.links[0].origin.xyz == sp.ImmutableMatrix([0, 0, sp.Rational(1, 2)])
    assert d.assumptions[0].name == "urdf" and d.assumptions[0].values == {}


def test_floating_joint_refused(tmp_path):
    refused(tmp_path, document(*ARM[:2], joint("j1", "floating", "base", "l1")), "joint 'j1'", "floating", "--lock")


def test_planar_joint_refused(tmp_path):
    refused(tmp_path, document(*ARM[:2], joint("j1", "planar", "base", "l1")), "joint 'j1'", "planar")


def test_locked_floating_joint_is_rigid(tmp_path):
    d = load_urdf(write(tmp_path, document(*ARM[:4], link("l3"), joint("j3", "floating", "l2", "l3"),
                                           joint("j2", "revolute", "l1", "l2"))), lock=["j3"])
    assert d.robot.n == 2 and d.robot.links[1].m == 2 and d.robot.links[1].origin.merged == ("l3",)


def test_unlocked_mimic_refused(tmp_path):
    mimic = '<axis xyz="0 0 1"/><mimic joint="j1" multiplier="1"/>'
    refused(tmp_path, document(*ARM[:4], joint("j2", "revolute", "l1", "l2", mimic)), "joint 'j2'", "mimic", "--lock")


def test_two_parents_refused(tmp_path):
    refused(tmp_path, document(*ARM, joint("j3", "revolute", "base", "l2")), "joint 'j3'", "'l2'", "two parents",
            "loop")


def test_cycle_without_root_refused(tmp_path):
    text = document(link("a"), link("b"), joint("ab", "revolute", "a", "b"), joint("ba", "revolute", "b", "a"))
    refused(tmp_path, text, "no root", "cycle")


def test_cycle_off_the_root_refused(tmp_path):
    text = document(*ARM, link("a"), link("b"), joint("ab", "revolute", "a", "b"), joint("ba", "revolute", "b", "a"))
    refused(tmp_path, text, "cycle", "'ab'", "'ba'")


def test_two_roots_refused(tmp_path):
    refused(tmp_path, document(*ARM, link("stray")), "2 root links", "'stray'")


def test_missing_link_refused(tmp_path):
    refused(tmp_path, document(*ARM[:2], joint("j1", "revolute", "base", "l11")), "joint 'j1'", "'l11' does not exist",
            "did you mean 'l1'")


def test_duplicate_name_refused(tmp_path):
    refused(tmp_path, document(*ARM, link("l1")), "duplicate link name 'l1'")


def test_tip_not_below_base_refused(tmp_path):
    refused(tmp_path, document(*ARM), "'l1' is not below the base link 'l2'", base="l2", tip="l1")


def test_a_base_below_the_root(tmp_path):
    r = load_urdf(write(tmp_path, document(*ARM)), base="l1", lock="j1").robot
    assert (r.n, r.base_frame, r.links[0].origin.name) == (1, "l1", "j2")
    refused(tmp_path, document(*ARM), "'l1' is not below the base link 'l1'", base="l1", tip="l1")


def test_moving_branch_off_chain_refused(tmp_path):
    text = document(*ARM, link("side"), joint("js", "prismatic", "l1", "side"))
    refused(tmp_path, text, "moving branch off the chain", "1 joint(s)", "with --lock js (", tip="l2")
    # without a tip, the two leaf bodies are the candidates
    refused(tmp_path, text, "2 leaf bodies", "'l2'", "'side'", "--tip")
    assert load_urdf(tmp_path / "robot.urdf", lock=["js"]).robot.links[0].origin.merged == ("side",)


def test_every_joint_to_lock_is_named_ready_to_paste(tmp_path):
    # fifteen branches (a mimic one and a name with a space among them): the message names all
    # fifteen as one --lock list, which a shell splits back into exactly these names
    import shlex

    names = [f"side {k}" if k == 3 else f"s{k}" for k in range(15)]
    branches = [part for k, name in enumerate(names) for part in (
        link(f"b{k}"), joint(name, "revolute", "l1", f"b{k}",
                             '<axis xyz="0 0 1"/>' + ('<mimic joint="j1"/>' if k == 5 else "")))]
    path = write(tmp_path, document(*ARM, *branches))
    message = refused(tmp_path, document(*ARM, *branches), "15 joint(s)", tip="l2")
    assert "more" not in message
    pasted = shlex.split(message.split(" with ", 1)[1].split(" (or choose", 1)[0])
    assert pasted == [w for name in names for w in ("--lock", name)] or sorted(pasted[1::2]) == sorted(names)
    assert load_urdf(path, tip="l2", lock=pasted[1::2]).robot.links[0].origin.merged == tuple(f"b{k}"
                                                                                           for k in range(15))


BAD_INERTIAL = {  # non-physical data, each as today's refusal words it; lumped into l2, the body stays physical
    "negative mass": ({"mass": "-0.5"}, "mass must be positive"),
    "not positive semi-definite": ({"inertia": 'ixx="0.01" ixy="0.012" ixz="0" iyy="0.01" iyz="0" izz="0.01"'},
                                   "not positive semi-definite"),
    "triangle inequality": ({"inertia": 'ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.025"'},
                            "triangle inequality"),
}
CAMERA = '<origin xyz="0.1 0 0" rpy="0 0 0"/>'  # a fixed joint's origin: the camera sits off l2's centre


def _on_l1(bad):
    return document(link("base"), link("l1", **bad), joint("j1", "revolute", "base", "l1"))


def _lumped_into_l2(bad, camera_extra=CAMERA):
    return document(*ARM, link("cam", **bad), joint("jc", "fixed", "l2", "cam", camera_extra))


@pytest.mark.parametrize("defect", list(BAD_INERTIAL))
def test_a_moving_links_non_physical_data_is_refused(tmp_path, defect):
    bad, words = BAD_INERTIAL[defect]
    refused(tmp_path, _on_l1(bad), "link 'l1'", words, "moving link of the chain", "--repair")


@pytest.mark.parametrize("defect", list(BAD_INERTIAL))
def test_a_lumped_links_non_physical_data_is_refused_when_strict(tmp_path, defect):
    bad, words = BAD_INERTIAL[defect]
    message = refused(tmp_path, _lumped_into_l2(bad), "link 'cam'", words, strict=True)
    assert "--repair" not in message  # today's refusal, word for word


@pytest.mark.parametrize("defect", list(BAD_INERTIAL))
def test_a_lumped_links_non_physical_data_is_kept_and_reported(tmp_path, defect):
    bad, words = BAD_INERTIAL[defect]
    d = load_urdf(write(tmp_path, _lumped_into_l2(bad)))
    assert [(r.link, r.body, r.action) for r in d.repairs] == [("cam", "l2", "kept as written")]
    assert words in d.repairs[0].defect and "'cam' (lumped into 'l2')" in d.repairs[0].message
    # as written, as Pinocchio lumps it: mass and inertia are the sums of the file's numbers (its
    # parser wants limits on a revolute joint; a continuous one has the same inertias)
    text = (tmp_path / "robot.urdf").read_text().replace('type="revolute"', 'type="continuous"')
    model = pin.buildModelFromUrdf(str(write(tmp_path, text, "continuous.urdf")))
    inertia = model.inertias[model.getJointId("j2")]
    link2 = d.robot.links[1]
    assert float(link2.m) == pytest.approx(inertia.mass, abs=1e-12)
    np.testing.assert_allclose(np.array(link2.inertia_matrix.tolist(), dtype=float), inertia.inertia, atol=1e-12)


def test_a_non_physical_total_is_refused_naming_the_lumped_link(tmp_path):
    # 1 kg m^2 about one axis, lumped as written into l2's 0.01: the body breaks the triangle inequality
    bad = {"inertia": 'ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="1"'}
    refused(tmp_path, _lumped_into_l2(bad, ""), "joint 'j2'", "link 'l2'", "'cam' lumped into it as written",
            "triangle inequality", "--repair")
    d = load_urdf(tmp_path / "robot.urdf", repair=True)
    assert [r.action for r in d.repairs] == ["clamped"] and _physical(d.robot.links[1].inertia)


# Tiago's antenna (base_antenna_left_link): principal moments (-3.5e-08, 3.5e-08, 9.1e-08)
ANTENNA = {"mass": "0.000001", "inertia": 'ixx="0.00000002371" ixy="0.00000006119" ixz="0.00000001179" '
                                          'iyy="0.00000002833" iyz="0.00000000774" izz="0.00000003849"'}


def _tensor(entries):
    ixx, ixy, ixz, iyy, iyz, izz = (float(v) for v in entries)
    return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])


def _physical(entries) -> bool:
    a, b, c = np.linalg.eigvalsh(_tensor(entries))
    return a >= -1e-15 * c and c <= a + b + 1e-15 * c


def _antenna_on_l2():
    # the antenna at the origin of an l2 of 0.1 kg m^2 about each axis: 5.3e-8 from physical is
    # 5.3e-7 of l2's moments, within CLAMP_RTOL (1e-6)
    heavy = 'ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"'
    return document(*ARM[:2], link("l2", inertia=heavy), *ARM[3:], link("cam", **ANTENNA),
                    joint("jc", "fixed", "l2", "cam", ""))


def test_a_degenerate_lumped_inertia_is_clamped_to_the_nearest_physical_one(tmp_path):
    # l2's lumped inertia is l2's own plus the clamped antenna's
    d = load_urdf(write(tmp_path, _antenna_on_l2()))
    (repair,) = d.repairs
    assert (repair.link, repair.body, repair.action) == ("cam", "l2", "clamped")
    assert "not positive semi-definite" in repair.defect and "5.3e-08 kg m^2" in repair.defect
    written = _tensor(ANTENNA["inertia"].replace('"', " ").split()[1::2])
    clamped = _tensor(d.robot.links[1].inertia) - 0.1 * np.eye(3)
    # (0.1 + 1e-7 is rounded to 16 digits: the antenna's part is known to about 1e-17)
    assert np.all(np.linalg.eigvalsh(clamped) >= -1e-16) and _physical(_upper(clamped + 1e-15 * np.eye(3)))
    assert np.linalg.norm(clamped @ written - written @ clamped) < 1e-22  # principal axes kept
    assert 5e-8 < np.linalg.norm(clamped - written) < 5.5e-8  # the nearest: 5.3e-8 away, not more
    # beyond the tolerance (l2 ten times lighter) it is kept as written
    assert [r.action for r in load_urdf(write(tmp_path, _lumped_into_l2(ANTENNA, ""), "light.urdf")).repairs] == [
        "kept as written"]
    # --strict refuses it as today; on a moving link it is refused, and --repair clamps it
    refused(tmp_path, _antenna_on_l2(), "link 'cam'", "not positive semi-definite", strict=True)
    refused(tmp_path, _on_l1(ANTENNA), "link 'l1'", "moving link", "--repair")
    (repair,) = load_urdf(tmp_path / "robot.urdf", repair=True).repairs
    assert (repair.link, repair.body, repair.action) == ("l1", "l1", "clamped")
    assert _physical(load_urdf(tmp_path / "robot.urdf", repair=True).robot.links[0].inertia)


def _upper(m):
    return [m[0, 0], m[0, 1], m[0, 2], m[1, 1], m[1, 2], m[2, 2]]


def test_repair_drops_a_link_whose_mass_is_not_positive(tmp_path):
    d = load_urdf(write(tmp_path, _lumped_into_l2({"mass": "-0.5"})), repair=True)
    assert [(r.link, r.action) for r in d.repairs] == [("cam", "dropped")]
    assert d.robot.links[1].m == 1 and d.robot.links[1].com == (0, 0, 0)  # l2 alone
    assert load_urdf(tmp_path / "robot.urdf").robot.links[1].m == sp.Rational(1, 2)  # as written


def test_strict_and_repair_exclude_each_other(tmp_path):
    refused(tmp_path, document(*ARM), "--strict", "--repair", strict=True, repair=True)


def test_only_what_the_chain_uses_is_judged(tmp_path):
    # HyQ's case: the fixed base's own inertia; a sensor on the base; a link above --base: none of
    # them enters the dynamics, so none is refused or reported, even under --strict
    bad = {"inertia": 'ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0.000003"'}
    text = document(link("world", **bad), link("base", **bad), joint("jw", "revolute", "world", "base"),
                    *ARM[1:], link("sensor", **bad), joint("js", "fixed", "base", "sensor"),
                    link("stand", **bad), joint("jst", "revolute", "base", "stand"))
    path = write(tmp_path, text)
    for options in ({}, {"strict": True}):
        d = load_urdf(path, base="base", tip="l2", lock=["jst"], **options)
        assert d.repairs == () and d.robot.n == 2 and d.robot.links[0].m == 1
    refused(tmp_path, text, "link 'base'", "moving link", lock=["jst"], tip="l2")  # from the root, base moves


def test_missing_inertial_data_refused(tmp_path):
    partial = 'ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0"'
    refused(tmp_path, document(link("base"), link("l1", inertia=partial), joint("j1", "revolute", "base", "l1")),
            "link 'l1'", "missing inertial data", "izz")
    no_mass = '<link name="l1"><inertial><inertia ' + INERTIA + '/></inertial></link>'
    refused(tmp_path, document(link("base"), no_mass, joint("j1", "revolute", "base", "l1")), "missing inertial data",
            "<mass>")


def test_a_link_without_inertial_is_massless(tmp_path):
    d = load_urdf(write(tmp_path, document(link("base"), '<link name="l1"/>', joint("j1", "revolute", "base", "l1"))))
    assert d.robot.links[0].m == 0 and d.robot.links[0].inertia == (0,) * 6


def test_malformed_xml_refused_with_its_line(tmp_path):
    text = document(*ARM).replace('<link name="l2">', '<link name="l2"', 1)
    line = next(k for k, row in enumerate(text.splitlines(), start=1) if '<link name="l2"' in row)
    refused(tmp_path, text, f"line {line}:")


def test_unknown_joint_type_refused(tmp_path):
    refused(tmp_path, document(*ARM[:4], joint("j2", "spherical", "l1", "l2")), "joint 'j2'", "unknown joint type",
            "spherical")


@pytest.mark.parametrize("option, value, fragment", [("lock", ["j22"], "--lock: no joint named 'j22'"),
                                                     ("tip", "l22", "--tip: no link named 'l22'"),
                                                     ("base", "bas", "--base: no link named 'bas'")])
def test_unknown_names_refused_with_a_suggestion(tmp_path, option, value, fragment):
    refused(tmp_path, document(*ARM), fragment, "did you mean", **{option: value})


@pytest.mark.parametrize("value", ["nan", "inf", "1e999", "-2e308", "0x10", "1/2", "1,5"])
def test_numbers_outside_the_grammar_refused(tmp_path, value):
    extra = f'<origin xyz="0 0 {value}"/><axis xyz="0 0 1"/>'
    refused(tmp_path, document(*ARM[:4], joint("j2", "revolute", "l1", "l2", extra)), "joint 'j2'", "origin xyz")


def test_non_finite_inertial_numbers_refused_naming_link_and_field(tmp_path):
    refused(tmp_path, _on_l1({"inertia": INERTIA.replace('ixz="0"', 'ixz="nan"')}), "link 'l1'", "<inertia ixz>",
            "not a number")
    refused(tmp_path, _on_l1({"mass": "1e400"}), "link 'l1'", "<mass value>", "beyond the range of a double")


@pytest.mark.parametrize("value", ["2.40741e-35", "1e-40", "2e30", "1.7e308", "4.9e-324"])
def test_any_finite_double_is_a_number(tmp_path, value):
    # iCub's head: <inertia ixz="2.40741e-35">; kept exactly as written
    inertia = INERTIA.replace('ixz="0"', f'ixz="{value}"') if float(value) < 1e-3 else INERTIA
    extra = f'<origin xyz="0 0 {value}"/><axis xyz="0 0 1"/>' if float(value) >= 1e-3 else None
    arm = document(*ARM[:2], link("l2", inertia=inertia), ARM[3],
                   joint("j2", "revolute", "l1", "l2", *([extra] if extra else [])))
    r = load_urdf(write(tmp_path, arm)).robot
    if extra:
        assert r.links[1].origin.xyz[2] == sp.Rational(value)
    else:
        assert r.links[1].inertia[2] == sp.Rational(value)


def test_vectors_need_three_numbers(tmp_path):
    extra = '<origin xyz="0 0" rpy="0 0 0"/>'
    refused(tmp_path, document(*ARM[:4], joint("j2", "revolute", "l1", "l2", extra)), "exactly 3 numbers")


def test_zero_axis_and_negative_damping_refused(tmp_path):
    refused(tmp_path, document(*ARM[:4], joint("j2", "revolute", "l1", "l2", '<axis xyz="0 0 0"/>')), "axis is zero")
    refused(tmp_path, document(*ARM[:4], joint("j2", "revolute", "l1", "l2", '<dynamics damping="-1"/>')),
            "damping", "negative")


BILLION_LAUGHS = """<?xml version="1.0"?>
<!DOCTYPE robot [
  <!ENTITY lol "lol">
  <!ENTITY lol2 "&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;">
  <!ENTITY lol3 "&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;">
  <!ENTITY lol9 "&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;">
]>
<robot name="&lol9;"><link name="base"/></robot>
"""

EXTERNAL = """<?xml version="1.0"?>
<!DOCTYPE robot [<!ENTITY secret SYSTEM "file:///etc/passwd">]>
<robot name="x"><link name="&secret;"/></robot>
"""


def test_billion_laughs_refused(tmp_path):
    refused(tmp_path, BILLION_LAUGHS, "line 2:", "document type declaration")


def test_external_entity_refused(tmp_path):
    refused(tmp_path, EXTERNAL, "document type declaration")


def test_entity_reference_without_declaration_refused(tmp_path):
    refused(tmp_path, document(*ARM).replace('name="l2"', 'name="&x;"', 1), "undefined entity")


def test_huge_file_refused_without_reading_it(tmp_path, monkeypatch):
    path = tmp_path / "huge.urdf"
    with open(path, "wb") as f:
        f.write(document(*ARM).encode())
        f.truncate(10 << 20)  # sparse: 10 MB that take no disk space
    def never(*args, **kwargs):  # the size is looked at, the file never opened
        raise AssertionError(f"opened {args[0]}")

    monkeypatch.setattr(urdf, "open", never, raising=False)
    with pytest.raises(ModelError, match=str(MAX_URDF_BYTES)):
        load_urdf(path)


@pytest.mark.slow
def test_the_largest_tree_is_read_in_bounded_time(tmp_path, monkeypatch):
    # MAX_TREE links in one fixed chain, each with a turned origin and inertia: every pose and
    # inertia composed and lumped into one body, in work linear in the links (not a hang): one
    # composition of poses per fixed joint, each on numbers (never growing symbolic products)
    from derive.readers.urdf import MAX_TREE

    chain = [link("base"), link("l1"), joint("j1", "revolute", "base", "l1")]
    turned = '<origin xyz="0.1 0.2 0.3" rpy="0.3 0.2 0.1"/>'
    for k in range(MAX_TREE - 2):
        chain += [link(f"f{k}", origin=turned), joint(f"k{k}", "fixed", f"f{k - 1}" if k else "l1", f"f{k}", turned)]
    compositions = []
    compose = urdf._Pose.__mul__

    def counted(self, other):
        pose = compose(self, other)
        compositions.append(all(x.is_Number for x in (*pose.R, *pose.p)))
        return pose

    monkeypatch.setattr(urdf._Pose, "__mul__", counted)
    r = load_urdf(write(tmp_path, document(*chain))).robot
    assert r.links[0].m == MAX_TREE - 1
    assert len(compositions) <= MAX_TREE and all(compositions)
    assert all(sp.sympify(x).is_Number for x in (*r.links[0].com, *r.links[0].inertia))


def test_too_many_elements_refused(tmp_path):
    text = document(*ARM, "<x/>" * 100_001)
    refused(tmp_path, text, "more than 100000 XML elements")


@pytest.mark.parametrize("weird", ["${prefix}link 1", "Gelenk ä 3", "it's \"quoted\"", "a<b>&c"])
def test_names_that_are_not_identifiers_are_kept_verbatim(tmp_path, weird):
    from xml.sax.saxutils import quoteattr

    attr = quoteattr(weird)
    text = document(link("base"), f'<link name={attr}/>',
                    f'<joint name={quoteattr(weird + " joint")} type="revolute"><parent link="base"/>'
                    f'<child link={attr}/></joint>')
    origin = load_urdf(write(tmp_path, text)).robot.links[0].origin
    assert (origin.frame, origin.name) == (weird, weird + " joint")


def test_a_robot_name_too_long_for_a_file_name_is_refused_while_reading(tmp_path):
    from derive.naming import MAX_ROBOT_NAME

    refused(tmp_path, document(*ARM, name="a" * 252), "the <robot name>", "252 characters", f"at most {MAX_ROBOT_NAME}",
            "--name")
    refused(tmp_path, document(*ARM), f"{MAX_ROBOT_NAME + 1} characters", name="b" * (MAX_ROBOT_NAME + 1))
    assert load_urdf(tmp_path / "robot.urdf", name="b" * MAX_ROBOT_NAME).robot.name == "b" * MAX_ROBOT_NAME


def test_robot_name_made_an_identifier(tmp_path):
    assert load_urdf(write(tmp_path, document(*ARM, name="2-DOF Arm"))).robot.name == "robot_2_dof_arm"
    assert load_urdf(write(tmp_path, document(*ARM, name="  "))).robot.name == "robot"
    refused(tmp_path, document(*ARM, name="numpy"), "reserved")
    refused(tmp_path, document(*ARM), "lower-case identifier", name="Arm")


def test_damping_and_friction_become_the_urdf_assumption(tmp_path):
    extra = '<axis xyz="0 1 0"/><dynamics damping="0.5" friction="0.25"/>'
    d = load_urdf(write(tmp_path, document(*ARM[:4], joint("j2", "prismatic", "l1", "l2", extra))))
    a = d.assumptions[0]
    fv2, fc2 = sp.symbols("fv2 fc2", real=True)
    assert a.values == {fv2: sp.Rational(1, 2), fc2: sp.Rational(1, 4)} and a.defaults == {"g": 9.81}
    assert d.robot.links[1].joint == PRISMATIC and d.robot.links[1].origin.axis == sp.ImmutableMatrix([0, 1, 0])


def test_a_tip_after_the_last_joint_is_the_tool(tmp_path):
    tool = joint("jt", "fixed", "l2", "flange", '<origin xyz="0.1 0 0" rpy="0 0 0"/>')
    d = load_urdf(write(tmp_path, document(*ARM, link("flange"), tool)), tip="flange")
    assert d.robot.n == 2 and d.robot.tool_frame == "flange" and d.robot.tool[0, 3] == sp.Rational(1, 10)
    assert d.robot.links[1].m == 2 and d.robot.links[1].com == (sp.Rational(1, 20), 0, 0)


def test_sha256_and_source(tmp_path):
    import hashlib

    path = write(tmp_path, document(*ARM))
    d = load_urdf(path)
    assert d.source == str(path) and d.sha256 == hashlib.sha256(path.read_bytes()).hexdigest()


# ---------------------------------------------------------------------------- example-robot-data

def test_ur5_chain():
    r = load_urdf(robot_file("ur5")).robot
    assert [l.origin.name for l in r.links] == ["shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint",
                                                "wrist_1_joint", "wrist_2_joint", "wrist_3_joint"]
    assert all(l.joint == REVOLUTE for l in r.links) and r.tool_frame == "wrist_3_link" and r.base_frame == "world"
    assert load_urdf(robot_file("ur5"), tip="tool0").robot.tool_frame == "tool0"


def test_numbers_kept_as_written():
    # shoulder_lift_joint: rpy="0.0 1.57079632679 0.0", not snapped to pi/2
    origin = load_urdf(robot_file("ur5")).robot.links[1].origin
    pitch = sp.Rational("1.57079632679")
    assert origin.rpy == (0, pitch, 0)
    assert origin.rotation[0, 0] == sp.Float(float(sp.N(sp.cos(pitch), 40))) and origin.rotation[0, 0] != 0


def test_panda_needs_its_fingers_locked():
    with pytest.raises(ModelError, match=r"joint 'panda_finger_joint2': a mimic joint .*--lock panda_finger_joint2"):
        load_urdf(robot_file("panda"))
    r = load_urdf(robot_file("panda"), lock=ROBOTS["panda"][1]).robot
    assert r.n == 7 and r.tool_frame == "panda_link7"


def test_the_branched_fixture_lumps_and_composes():
    d = load_urdf(robot_file("branched"), lock=["finger_joint"], tip="flange")
    r = d.robot
    assert (r.name, d.title, r.base_frame, r.tool_frame) == ("branched_test_arm", "Branched Test-Arm", "world", "flange")
    assert [l.joint for l in r.links] == [REVOLUTE, PRISMATIC, REVOLUTE]
    assert [l.origin.merged for l in r.links] == [("l1b", "side", "side2"), (), ("finger", "flange")]
    # composed poses (a fixed joint before the moving one) have no single rpy; j3's is as written
    assert [l.origin.rpy for l in r.links] == [(), (), (sp.Rational(2, 5), 0, 0)]
    fv1, fc1 = sp.symbols("fv1 fc1", real=True)
    assert d.assumptions[0].values == {fv1: sp.Rational(1, 5), fc1: sp.Rational(1, 10)}


def test_kinova_continuous_joints_are_revolute():
    r = load_urdf(robot_file("kinova")).robot
    assert r.n == 6 and all(l.joint == REVOLUTE for l in r.links)


# ---------------------------------------------------------------------------- against Pinocchio

def _rodrigues(axis, angle):
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * (k @ k)


def _forward_kinematics(robot, q):
    # the JointOrigins composed: T_i = T_{i-1} [R p] motion(axis, q_i), independently of derive
    frames, t = [], np.eye(4)
    for link, qi in zip(robot.links, q):
        fixed, motion = np.eye(4), np.eye(4)
        fixed[:3, :3] = np.array(link.origin.rotation.tolist(), dtype=float)
        fixed[:3, 3] = np.array(link.origin.xyz, dtype=float).ravel()
        axis = np.array(link.origin.axis, dtype=float).ravel()
        if link.joint == REVOLUTE:
            motion[:3, :3] = _rodrigues(axis, qi)
        else:
            motion[:3, 3] = axis * qi
        t = t @ fixed @ motion
        frames.append(t)
    return frames


def _pinocchio(key):
    model = pin.buildModelFromUrdf(str(robot_file(key)))
    locked = [model.getJointId(name) for name in ROBOTS[key][1]]
    if locked:
        model = pin.buildReducedModel(model, locked, pin.neutral(model))
    return model


def _configuration(model, robot, q):
    # continuous joints take (cos q, sin q) in Pinocchio's configuration
    config = pin.neutral(model)
    for link, qi in zip(robot.links, q):
        j = model.joints[model.getJointId(link.origin.name)]
        config[j.idx_q:j.idx_q + j.nq] = [np.cos(qi), np.sin(qi)] if j.nq == 2 else [qi]
    return config


@pytest.mark.parametrize("key, tip", [(key, None) for key in ROBOTS] + [("branched", "flange"), ("ur5", "tool0")])
def test_placements_match_pinocchio(key, tip):
    robot = load_urdf(robot_file(key), lock=ROBOTS[key][1], tip=tip).robot
    model = _pinocchio(key)
    assert model.njoints - 1 == robot.n
    data = model.createData()
    rng = np.random.default_rng(7)
    tip = model.getFrameId(robot.tool_frame)
    for _ in range(3):
        q = rng.uniform(-np.pi, np.pi, robot.n)
        pin.framesForwardKinematics(model, data, _configuration(model, robot, q))
        frames = _forward_kinematics(robot, q)
        for link, t in zip(robot.links, frames):
            np.testing.assert_allclose(t, data.oMi[model.getJointId(link.origin.name)].homogeneous, atol=1e-9)
        tool = frames[-1] @ np.array(robot.tool.tolist(), dtype=float)
        np.testing.assert_allclose(tool, data.oMf[tip].homogeneous, atol=1e-9)


@pytest.mark.parametrize("key", list(ROBOTS))
def test_lumped_inertias_match_pinocchio(key):
    robot = load_urdf(robot_file(key), lock=ROBOTS[key][1]).robot
    model = _pinocchio(key)
    for link in robot.links:
        inertia = model.inertias[model.getJointId(link.origin.name)]
        assert float(link.m) == pytest.approx(inertia.mass, abs=1e-9)
        np.testing.assert_allclose(np.array(link.com, dtype=float), inertia.lever, atol=1e-9)
        np.testing.assert_allclose(np.array(link.inertia_matrix.tolist(), dtype=float), inertia.inertia, atol=1e-9)


def test_the_generated_inverse_dynamics_match_pinocchio(tmp_path):
    # end to end on the double pendulum: the generated Python module's inverse dynamics at the URDF's
    # masses (friction off) against Pinocchio's RNEA; the LaTeX document is left out (it prints DH tables)
    import types

    from derive import backends
    from derive.app import Stages, derive_robot

    description = load_urdf(robot_file("double_pendulum"), name="double_pendulum")
    files = derive_robot(description, Stages(verbose=False), targets=(backends.C, backends.PYTHON))
    module = types.ModuleType("double_pendulum")
    exec(compile(files["python/double_pendulum.py"], "double_pendulum.py", "exec"), module.__dict__)
    p = {k: 0.0 if k.startswith(("fv", "fc")) else v for k, v in module.urdf_params(g=9.81).items()}
    model = pin.buildModelFromUrdf(str(robot_file("double_pendulum")))
    data = model.createData()
    for q, qd, qdd in np.random.default_rng(3).normal(size=(3, 3, 2)):
        np.testing.assert_allclose(module.inverse_dynamics(q, qd, qdd, p), pin.rnea(model, data, q, qd, qdd), atol=1e-9)


def test_rotation_entries_within_the_unit_roundoff_of_0_or_1_are_exact():
    # the Panda writes pi/2 as the nearest double, whose cosine is 6.1e-17: the entries become the
    # exact 0 and 1 it stands for; UR's 1.57079632679 leaves 4.9e-12, which is no rounding and stays
    panda = load_urdf(robot_file("panda"), lock=ROBOTS["panda"][1]).robot
    entries = [e for link in panda.links for e in link.origin.rotation]
    assert all(e in (0, 1, -1) and isinstance(e, sp.Integer) for e in entries)
    ur5 = load_urdf(robot_file("ur5")).robot
    tiny = [float(e) for link in ur5.links for e in link.origin.rotation if e.is_Float and abs(e) < 1e-6]
    exact = float(sp.cos(sp.Rational("1.57079632679")).evalf(30))  # 4.8966e-12, of the number as written
    assert tiny and all(abs(t) == exact for t in tiny)


# ---------------------------------------------------------------------------- robots as they are (issue 24)

@pytest.mark.parametrize("key", ["pr2_right_arm", "tiago_arm", "icub_left_arm", "anymal_c_lf_leg", "hyq_lf_leg"])
def test_robots_as_they_are_load_and_lump_as_pinocchio_does(key):
    # each was refused for a link with no say in its chain; the lumped inertias of the chain against
    # Pinocchio's reduced model of the same file (derived code: tests/test_urdf.py)
    from urdf_robots import AS_THEY_ARE, pinocchio_chain

    relative, options = AS_THEY_ARE[key]
    path = _robots() / relative
    d = load_urdf(path, **options)
    model, _, _ = pinocchio_chain(path, options["tip"], options.get("base"))
    assert [model.names[j] for j in range(1, model.njoints)] == [l.origin.name for l in d.robot.links]
    for link in d.robot.links:
        inertia = model.inertias[model.getJointId(link.origin.name)]
        assert float(link.m) == pytest.approx(inertia.mass, rel=1e-12)
        np.testing.assert_allclose(np.array(link.com, dtype=float), inertia.lever, atol=1e-12)
        np.testing.assert_allclose(np.array(link.inertia_matrix.tolist(), dtype=float), inertia.inertia, atol=1e-12)
    # HyQ's foot (lumped into the lower leg) is the one repair: kept as written, as Pinocchio keeps it
    expected = [("lf_foot", "lf_lowerleg", "kept as written")] if key == "hyq_lf_leg" else []
    assert [(r.link, r.body, r.action) for r in d.repairs] == expected


def test_strict_refuses_a_lumped_placeholder_in_a_real_file():
    # PR2's head: sensor_mount_link (principal moments 0.001, 0.001, 0.01) and double_stereo_link
    # are fixed to the tilting head, so they are lumped into it: kept and reported by default,
    # refused (as today) when strict
    from urdf_robots import AS_THEY_ARE

    relative, options = AS_THEY_ARE["pr2_right_arm"]
    arm = ["r_shoulder_pan_joint", "r_shoulder_lift_joint", "r_upper_arm_roll_joint", "r_elbow_flex_joint",
           "r_forearm_roll_joint", "r_wrist_flex_joint", "r_wrist_roll_joint"]
    head = {"base": "torso_lift_link", "tip": "head_tilt_link",
            "lock": [j for j in options["lock"] if not j.startswith("head_")] + arm}
    path = _robots() / relative
    with pytest.raises(ModelError, match="link 'sensor_mount_link' inertial.inertia: .* triangle inequality"):
        load_urdf(path, strict=True, **head)
    d = load_urdf(path, **head)
    assert sorted((r.link, r.body, r.action) for r in d.repairs) == [
        ("double_stereo_link", "head_tilt_link", "kept as written"),
        ("sensor_mount_link", "head_tilt_link", "kept as written")]
