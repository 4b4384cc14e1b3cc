"""The robot registry: every robot planlearn ships, by name, each a description file (docs/own-robot.md).

``--robot NAME`` picks one of :data:`ROBOTS`; ``--robot path/to/robot.toml`` brings another (read and checked by
:func:`planlearn.gait.robots.spec.load_robot_spec`). ``cycloid``, the paper's biped, is the default.
"""

from __future__ import annotations

from pathlib import Path

from planlearn.errors import InputError
from planlearn.gait.robots.spec import RobotSpec, load_robot_spec

MODELS = Path(__file__).resolve().parent / "models"

ROBOTS: dict[str, Path] = {
    "cycloid": MODELS / "cycloid.toml",  # the Cycloid-II-like biped (docs/biped.md)
    "quadruped": MODELS / "quadruped.toml",  # a small AX-12 quadruped with a crawl gait (docs/own-robot.md)
}
"""The robots planlearn ships, by name: each one's description file (TOML)."""
DEFAULT_ROBOT = "cycloid"
"""The robot a gait command learns on unless told: the Cycloid-II-like biped."""


def robot_path(robot: str) -> Path:
    """The description file of a registered name, or ``robot`` itself as a path.

    Raises:
        InputError: ``robot`` is neither a registered name nor looks like a path.
    """
    if robot in ROBOTS:
        return ROBOTS[robot]
    if not robot.endswith(".toml") and "/" not in robot and "\\" not in robot:
        raise InputError(robot, f"no such robot; the robots are {', '.join(ROBOTS)}, or give a description file")
    return Path(robot)


def robot_spec(robot: str = DEFAULT_ROBOT) -> RobotSpec:
    """The description of a registered robot or of a description file, read and checked now (under a millisecond).

    Args:
        robot: a name of [`ROBOTS`][] or the path of a description file.

    Returns:
        The description.

    Raises:
        InputError: an unknown name, or a description file that cannot be read or has a mistake.
    """
    return load_robot_spec(robot_path(robot).resolve())
