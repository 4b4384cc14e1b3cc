"""The paper's eight actions (§2): each a pair of wheel speeds, by name and by number; the drives and wheels of
``models/rover.xml`` that carry them out."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Action:
    """One of the rover's actions, by ``name``: the ``left`` and ``right`` wheels' speeds as fractions of full speed
    (-1 to 1, positive drives forward)."""

    name: str
    left: float
    right: float


ACTIONS: dict[str, Action] = {
    a.name: a
    for a in (
        Action("forward-left", 0.0, 1.0),
        Action("forward", 1.0, 1.0),
        Action("forward-right", 1.0, 0.0),
        Action("spin-left", -1.0, 1.0),
        Action("spin-right", 1.0, -1.0),
        Action("back-left", 0.0, -1.0),
        Action("back", -1.0, -1.0),
        Action("back-right", -1.0, 0.0),
    )
}
"""The paper's eight actions by name, in its order (§2). Spins counter-rotate the sides; the backward turns reverse
along the forward turns' arcs: ``back-left`` ends behind and to the left, like a car reversing with the wheel left."""
ACTION_NAMES: tuple[str, ...] = tuple(ACTIONS)
"""The eight action names in the paper's order; an action's index here is its number (``Rover.apply(1)``)."""
LEFT_DRIVES = ("drive_fl", "drive_rl")
RIGHT_DRIVES = ("drive_fr", "drive_rr")
WHEEL_JOINTS = ("wheel_fl", "wheel_rl", "wheel_fr", "wheel_rr")  # the wheels' hinge joints in models/rover.xml
