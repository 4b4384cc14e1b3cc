"""A robot as data: the registry, the description files and their checks, each failure one line naming the file.

The checks a user meets when bringing a robot (docs/own-robot.md): a bad description file (TOML, keys, values), a
description that names what its MJCF does not have, a domain quantity the binding does not bind, and a joint range
the domain's solved constraints contradict."""

from __future__ import annotations

from pathlib import Path

import pytest

from planlearn.errors import InputError
from planlearn.gait.learning.experiment import GaitConfig, problem
from planlearn.gait.planning.domains import parse_domain
from planlearn.gait.robots import binding
from planlearn.gait.robots.registry import DEFAULT_ROBOT, MODELS, ROBOTS, robot_path, robot_spec
from planlearn.gait.robots.robot import JOINTS, PAD_SENSORS, QUANTITY_JOINTS, QUANTITY_SENSORS, SCENE_XML, SIDES
from planlearn.gait.robots.spec import load_robot_spec
from planlearn.sim import load_model

QUADRUPED = (MODELS / "quadruped.toml").read_text()


def _copy(tmp_path: Path, text: str, name: str = "robot.toml") -> Path:
    """A description beside copies of the quadruped's MJCF and domain, so its relative paths resolve."""
    for f in ("quadruped.xml", "quadruped_scene.xml"):
        (tmp_path / f).write_text((MODELS / f).read_text())
    (tmp_path / "domains").mkdir(exist_ok=True)
    (tmp_path / "domains" / "crawl.domain").write_text(
        (MODELS.parents[1] / "language" / "domains" / "crawl.domain").read_text()
    )
    path = tmp_path / name
    path.write_text(text.replace('"../../language/domains/crawl.domain"', '"domains/crawl.domain"'))
    return path


def test_the_registry_holds_the_biped_by_default_and_the_quadruped() -> None:
    assert DEFAULT_ROBOT == "cycloid" and set(ROBOTS) == {"cycloid", "quadruped"}
    cycloid = robot_spec()
    assert cycloid == robot_spec("cycloid") and cycloid is not robot_spec("cycloid"), "read when asked, never cached"
    # the module constants the hardware layer and the environment use are the cycloid's description
    assert cycloid.joints == JOINTS and cycloid.foot_names == SIDES == ("Left", "Right")
    assert dict(cycloid.quantity_joints) == QUANTITY_JOINTS and dict(cycloid.quantity_sensors) == QUANTITY_SENSORS
    assert {f.name: f.sensors for f in cycloid.feet} == PAD_SENSORS
    assert Path(cycloid.scene) == SCENE_XML.resolve() and cycloid.domain.endswith("walking.domain")
    quad = robot_spec("quadruped")
    assert quad.foot_names == ("FL", "FR", "HL", "HR") and len(quad.joints) == 12
    assert quad.domain.endswith("crawl.domain") and quad.target_m == 0.3
    assert robot_path(str(MODELS / "quadruped.toml")) == MODELS / "quadruped.toml"


def test_a_description_is_read_when_asked_so_an_edit_is_seen(tmp_path) -> None:
    path = _copy(tmp_path, QUADRUPED)
    assert robot_spec(str(path)).target_m == 0.3
    path.write_text(path.read_text().replace("target_m = 0.3", "target_m = 0.25"))
    assert robot_spec(str(path)).target_m == 0.25


def test_an_unknown_robot_name_is_one_line_listing_the_robots() -> None:
    with pytest.raises(InputError, match="no such robot; the robots are cycloid, quadruped"):
        robot_spec("hexapod")


@pytest.mark.parametrize(
    "old, new, message",
    [
        ('name = "quadruped"', 'name = "quadruped"\ncolour = "red"', "colour: unknown key; expected one of name"),
        ('torso = "torso"\n', "", "torso: missing"),
        ('"theta(Hip.x, FL)" = { fl_hip_pitch = 1 }', '"theta(Hip.x, FL)" = { fl_hip_pitch = 2 }',
         'binding."theta(Hip.x, FL)".fl_hip_pitch: expected the sign 1 or -1, got 2'),
        ('"theta(Hip.x, FL)" = { fl_hip_pitch = 1 }', '"theta(Hip.x, FL)" = { fl_hip_yaw = 1 }',
         'binding."theta(Hip.x, FL)".fl_hip_yaw: not one of the servo joints listed in \'joints\''),
        ("height_m = 0.06", 'height_m = "low"', "fall.height_m: expected a number in [0, 10], got 'low'"),
        ('scene = "quadruped_scene.xml"', 'scene = "nowhere.xml"', "scene: no such file"),
        ('progress = "com-and-feet"', 'progress = "gps"', "trial.progress: expected one of com-and-feet, com, feet"),
        ('sensors = ["fl_touch"]', 'sensors = ["fl_touch"]\nlabels = ["a", "b"]',
         "feet.FL.labels: expected one label per sensor (1), got 2"),
        ('force = "Force(FR)"', 'force = "Force(FL)"', "feet.FR.force: Force(FL) is already the reading of feet.FL"),
        ("[fall]", "[fall\n", "not valid TOML"),
    ],
    ids=["unknown key", "missing", "sign", "joint", "number", "file", "progress", "labels", "force", "toml"],
)  # fmt: skip
def test_a_bad_description_is_one_line_naming_the_file_and_key(tmp_path, old: str, new: str, message: str) -> None:
    assert old in QUADRUPED
    path = _copy(tmp_path, QUADRUPED.replace(old, new, 1))
    with pytest.raises(InputError) as err:
        load_robot_spec(path)
    text = str(err.value)
    assert text.startswith(str(path)) and message in text and "\n" not in text, text


@pytest.mark.parametrize(
    "old, new, message",
    [
        ('"fl_knee",', '"fl_kne",', "joints: 'fl_kne' is not a joint of quadruped_scene.xml (its joints: root,"),
        ('sensors = ["hl_touch"]', 'sensors = ["hl_toe"]', "feet.HL.sensors: 'hl_toe' is not a sensor of"),
        ('body = "hr_foot"', 'body = "hr_paw"', "feet.HR.body: 'hr_paw' is not a body of quadruped_scene.xml"),
        ('keyframe = "stand"', 'keyframe = "sit"', "keyframe: 'sit' is not a keyframe of quadruped_scene.xml"),
    ],
    ids=["joint", "sensor", "body", "keyframe"],
)
def test_a_description_naming_what_its_mjcf_lacks_is_one_line(tmp_path, old: str, new: str, message: str) -> None:
    text = QUADRUPED.replace(old, new, 1)
    if "fl_kne" in new:  # the binding names the listed joint
        text = text.replace("{ fl_knee = 1 }", "{ fl_kne = 1 }")
    spec = load_robot_spec(_copy(tmp_path, text))
    with pytest.raises(InputError) as err:
        binding.check_model(spec, load_model(spec.scene), spec.scene)
    assert str(err.value).startswith(spec.path) and message in str(err.value), err.value


def test_a_domain_quantity_the_binding_does_not_bind_is_one_line(tmp_path) -> None:
    # the walking domain's ankles are not the quadruped's; and a binding that forgets one of its knees
    with pytest.raises(InputError, match=r"quadruped\.toml: binding: theta\(Hip\.y, Left\) \(declared at .*walking"):
        problem(GaitConfig(robot="quadruped"))
    spec = load_robot_spec(_copy(tmp_path, QUADRUPED.replace('"theta(Knee.x, HR)" = { hr_knee = 1 }\n', "")))
    domain = parse_domain(Path(robot_spec("quadruped").domain).read_text(), "crawl.domain")
    with pytest.raises(InputError) as err:
        binding.check_domain(spec, domain)
    text = str(err.value)
    assert "binding: theta(Knee.x, HR) (declared at crawl.domain:" in text and "is bound to no joint" in text, text


# A toy domain on the quadruped: one knee up and down. Its knee may reach 2.6 rad; the MJCF's knee stops at 2.2.
TOY = """domain toy
type Leg = {HL, FL, HR, FR}
quantity theta(Knee.x, Leg) rad in [0, 2.6]
sensor   Force(Leg) N in [0, 12]
initial: theta(Knee.x, HL) = 0.8 and Force(HL) > 0
action Up(x) forward
  where x in Leg, x = HL
  pre: theta(Knee.x, x) <= 1
  add: theta(Knee.x, x) > 1
  implementation:
    set theta(Knee.x, x)
action Down(x)
  where x in Leg, x = HL
  pre: theta(Knee.x, x) > 1
  add: theta(Knee.x, x) <= 1
  implementation:
    set theta(Knee.x, x)
"""


def test_a_joint_range_the_domain_contradicts_is_one_line_naming_both(tmp_path) -> None:
    toy = tmp_path / "toy.domain"
    toy.write_text(TOY)
    with pytest.raises(InputError) as err:
        problem(GaitConfig.for_robot("quadruped", domain_path=str(toy)))
    text = str(err.value)
    assert text.startswith(f"{toy}:3:1: the plan's constraints let 1:Up(HL) command theta(Knee.x, HL) in [1.001, 2.6]")
    assert "joint hl_knee to [1.001, 2.6] outside its range [-0.05, 2.2] in quadruped.xml" in text and "\n" not in text
    toy.write_text(TOY.replace("[0, 2.6]", "[0, 2.2]"))
    assert problem(GaitConfig.for_robot("quadruped", domain_path=str(toy))).plan.loop, "within the range: no error"
