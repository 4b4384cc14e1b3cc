"""The envisaging rover: it maps the field from its own range images and plans every action in that model.

The paper's conclusion to §2: "considerable advantage can be gained by creating a model of a robot's environment
from sensor data. The model can be used to envisage many possible future states of the robot". Before each
one-second action, :class:`EnvisagePolicy`

1. **senses**: one range frame from its own imager (realistic noise on: ``EnvisageConfig.imager``), placed in the
   world with the tracked pose and attitude and fused into its :class:`~planlearn.terrain.world.mapping.TerrainMap`;
2. **models**: turns the map into a step field (unknown cells filled by ``EnvisageConfig.unknown``) and compiles a
   MuJoCo scene of it with the nominal rover (a few milliseconds on a pallet; the world's reality gap, if any, is
   not in it); the model rover starts from the world rover's own state (joint angles, velocities, tracked pose);
3. **envisages**: runs the A* instructor in that model towards the farthest goal the map supports (a receding
   horizon: the far end of the mapped rows ahead, at most ``horizon_m`` ahead, or the field's goal line), with the
   learned tree, if given, as its prior (it orders each node's children and discounts the tree's action);
4. **acts**: returns the first action of the path (or keeps the first ``act_k``); when the budget ends before the
   local goal, of the path to the envisaged state nearest it (an anytime search); when no action survives in the
   model, the prior's action (forward without a tree).

It never reads the true field: at construction it takes the field's footprint (rows, columns, post width: what a
course's operator knows) and afterwards only the rover's sensors and state. ``tests/terrain/control/
test_envisage.py`` swaps the true field for one that refuses to be read and checks every decision is unchanged.
"""

from __future__ import annotations

import math
import time
import zlib
from dataclasses import asdict, dataclass, field, replace
from typing import Any

import numpy as np

from planlearn.terrain.control.identification import IdentifyConfig, PhysicsIdentifier
from planlearn.terrain.control.instructor import Instructor, InstructorConfig, survives
from planlearn.terrain.learning.features import FeatureConfig, FeatureExtractor
from planlearn.terrain.learning.sensing import sense
from planlearn.terrain.learning.trees import TreeModel
from planlearn.terrain.world.mapping import (
    UNKNOWN_FILLS,
    Footprint,
    MapConfig,
    TerrainMap,
    fuse_frame,
    tracked_chassis_pose,
)
from planlearn.terrain.world.physics import NOMINAL_WORLD, WorldPhysics
from planlearn.terrain.world.rover import Pose, Rover, RoverSnapshot
from planlearn.terrain.world.sensors import RangeImager, RangeImagerConfig
from planlearn.terrain.world.stepfield import FieldConfig

# The SR-3000's range noise: about 1 cm at 1 m, growing with range as a time-of-flight camera's does (docs/terrain.md,
# "Sensors" and "Mapping"); the map's benchmark (terrain-mapping) uses the same.
REALISTIC_IMAGER = RangeImagerConfig(noise_sd_per_m=0.01)
_SENSING_STREAM = 0x5E45E  # tags the imager-noise stream of a run
# How the learned tree guides the search: not at all; by ordering A*'s children and discounting its action; or by
# first following it in the model ("dive") and searching only when that does not reach the local goal.
PRIORS = ("none", "order", "dive")


@dataclass(frozen=True)
class EnvisageConfig:
    """The search per decision, the receding horizon, the model's assumption for unseen cells and the sensing."""

    # Plain (eager) A*'s expansions per decision, each simulating 8 one-second actions in the model (``lazy``
    # off). 20: on the settings benchmark's 24 held-out fields as many crossings as 40, at 2.8 expansions per
    # decision against 5.4 and a p95 of 1.7 s against 2.3 s (terrain-envisage-settings, before lazy search).
    budget: int = 20
    # Deferred generation (InstructorConfig.lazy): an action is simulated only when its estimated child comes
    # first, and ``lazy_budget`` simulated actions (the goal lookahead's too) bound a decision's search instead of
    # ``budget`` expansions of 8. On by default: on development fields (seeds 5000-) rubble 47/50 against 43/50,
    # varied diagonal hills 57/60 against 52/60, random 30/30 both, 3-pallet courses 12/20 against 11/20,
    # at a third of the simulated actions per decision (docs/terrain.md, "Lazy search"). 80: 60 lost 2 of 20
    # development rubble fields.
    lazy: bool = True
    lazy_budget: int = 80
    # The local goal counts only from a state that survives this many more actions in the model (the dive's end
    # too): InstructorConfig.goal_lookahead. 1: on 30 development varied hills (seeds 5020-) 25 crossings against 22
    # without, 2 the same 25 (docs/terrain.md, "Diagonal hills").
    goal_lookahead: int = 1
    # The anytime path (budget spent before the local goal) stops this far inside the sides while it can:
    # InstructorConfig.partial_side_margin_m. 0.15 m: development varied hills 5020- and 5050- 52/60 against 49/60,
    # rubble 28/30 both (docs/terrain.md, "Diagonal hills"; 0.0 lets the path end anywhere).
    partial_side_margin_m: float = 0.15
    # ... and ranks a state headed into that margin after those that are not: InstructorConfig.partial_side_heading.
    # Off: it trades rubble for hills. Development perpendicular hills (seeds 6000-) 100/100 against 98/100 and
    # varied hills 58/60 against 57/60, but rubble 5050- 42/50 against 46/50; held out, +1 perpendicular hill,
    # +2 varied hills, -5 rubble fields of 50 (docs/terrain.md, "Diagonal hills").
    partial_side_heading: bool = False
    weight: float = 2.0  # the instructor's heuristic weight
    # The local goal is at most this far ahead of the rover. 0.7: development perpendicular hills (seeds 6000-) 100/100
    # against 98/100 at 1 m, validation ones (37000-) 100/100 against 98/100, rubble 91/100 and 86/100 against 93 and
    # 87, varied hills 56/60 against 57/60, courses 13/20 against 12/20 (docs/terrain.md, "Diagonal hills").
    horizon_m: float = 0.7
    min_known_share: float = 0.5  # a row of the corridor ahead counts as mapped when this share of it is known
    corridor_m: float = 0.6  # the width of the corridor (centred on the rover) that decides how far is mapped
    unknown: str = "neighbours"  # what the model puts in unseen cells (mapping.UNKNOWN_FILLS)
    act_k: int = 1  # actions of each path executed before searching again
    prior: str = "dive"  # how the tree (when given) guides the search: one of PRIORS
    prior_discount: float = 0.25  # "order" and "dive": the tree's action costs 1 - this in A*
    dive_actions: int = 8  # "dive": the most actions the tree may take in the model to reach the local goal
    # The model's physics step (None: the world scene's, 5 ms). A coarser step is a cheaper envisaged second.
    model_timestep_s: float | None = None
    # Real time: the search expands no node once the decision has taken this long (wall clock; the expansion under
    # way finishes, ~50 ms), and the rover acts on the best path so far. None: only ``budget`` bounds it, and a
    # run is the same on every machine; with a deadline, a slower or busier machine searches less.
    deadline_s: float | None = None
    # The physics the model assumes (friction and mass scales; its actuation noise is ignored): nominal by default.
    model_world: WorldPhysics = NOMINAL_WORLD
    # Learn the world's friction and mass from the rover's own motion and plan with them (identification.py);
    # None: the model keeps ``model_world``. On by default: under the reality gap (friction 0.8, mass
    # 1.15, noise 5 %) it kept 10 of 10 development random fields (seeds 5200–; 8 without); with its level gate
    # it left nominal runs as they were (diagonal hills 5/10 both); figures of record: terrain-reality-gap.
    identify: IdentifyConfig | None = field(default_factory=IdentifyConfig)
    imager: RangeImagerConfig = REALISTIC_IMAGER
    # The map snaps known heights to the course's height unit, as an operator knows the lumber (the generator's
    # half-cubic 5 cm): worth 25 points on held-out rubble before the map's ceilings, none since on the 12 of
    # terrain-envisage-settings (11/12 both), with fewer simulated actions a decision. None: not snapped.
    map: MapConfig = field(default_factory=lambda: MapConfig(unit_m=FieldConfig().unit_m))

    def __post_init__(self) -> None:
        for name in ("budget", "lazy_budget"):
            value = getattr(self, name)
            if not (isinstance(value, int) and value >= 1):
                raise ValueError(f"EnvisageConfig.{name} must be a whole number ≥ 1, got {value!r}")
        if not (isinstance(self.goal_lookahead, int) and self.goal_lookahead >= 0):
            raise ValueError(f"EnvisageConfig.goal_lookahead must be a whole number ≥ 0, got {self.goal_lookahead!r}")
        if not (isinstance(self.act_k, int) and self.act_k >= 1):
            raise ValueError(f"EnvisageConfig.act_k must be a whole number ≥ 1, got {self.act_k!r}")
        if self.prior not in PRIORS:
            raise ValueError(f"EnvisageConfig.prior: {self.prior!r}; known: {', '.join(PRIORS)}")
        if self.unknown not in UNKNOWN_FILLS:
            raise ValueError(f"EnvisageConfig.unknown: {self.unknown!r}; known: {', '.join(UNKNOWN_FILLS)}")
        if self.deadline_s is not None and not (math.isfinite(self.deadline_s) and self.deadline_s > 0):
            raise ValueError(f"EnvisageConfig.deadline_s must be None or a finite number > 0, got {self.deadline_s!r}")
        if self.model_timestep_s is not None and not (
            math.isfinite(self.model_timestep_s) and self.model_timestep_s > 0
        ):
            raise ValueError(f"EnvisageConfig.model_timestep_s must be None or > 0, got {self.model_timestep_s!r}")
        for name in ("horizon_m", "corridor_m", "weight"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"EnvisageConfig.{name} must be a finite number > 0, got {value!r}")
        if not 0.0 < self.min_known_share <= 1.0:
            raise ValueError(f"EnvisageConfig.min_known_share must be in (0, 1], got {self.min_known_share!r}")

    @property
    def instructor(self) -> InstructorConfig:
        return InstructorConfig(
            budget=self.lazy_budget if self.lazy else self.budget, weight=self.weight,
            goal_lookahead=self.goal_lookahead, partial_side_margin_m=self.partial_side_margin_m,
            partial_side_heading=self.partial_side_heading, lazy=self.lazy,
        )  # fmt: skip


def envisage_json(config: EnvisageConfig) -> dict[str, Any]:
    """The settings as an evaluation record keeps them (plain JSON: nested settings as objects)."""
    return asdict(config)


@dataclass(frozen=True)
class Decision:
    """What one decision cost and found (the figures the benchmarks report)."""

    wall_s: float  # map update + scene build + search
    how: str  # "search" (A*), "dive" (the tree's actions reached the local goal in the model), "kept" (act_k > 1)
    status: str = ""  # the search's ("found", "exhausted", "budget", "stopped": the deadline), "" when it kept a path
    expanded: int = 0
    simulated_actions: int = 0
    goal_x_m: float = math.nan


class EnvisagePolicy:
    """The envisaging controller for one run (see the module's docstring); ``figures()`` summarises its decisions."""

    def __init__(
        self,
        rover: Rover,
        config: EnvisageConfig = EnvisageConfig(),
        model: TreeModel | None = None,
        features: FeatureConfig | None = None,
        seed: int = 0,
        field_id: str = "",
    ) -> None:
        self.config = config
        self.footprint = Footprint.of(rover.field)  # the only look at the field: its grid, never its heights
        self.map = TerrainMap(self.footprint, config.map)
        self._imager = RangeImager(rover.sim, config.imager)
        # its own stream: the random controller draws from [seed, crc32(field id)], and the two must not correlate
        self._rng = np.random.default_rng([seed, _SENSING_STREAM, zlib.crc32(field_id.encode())])
        self._instructor = Instructor(config.instructor)
        self._tree = model if config.prior != "none" else None
        self._extractor = FeatureExtractor(features or FeatureConfig())
        if self._tree is not None and tuple(self._extractor.names) != self._tree.feature_names:
            raise ValueError("the prior's tree was trained on other features than this configuration extracts")
        self._kept: list[str] = []
        self._identifier = PhysicsIdentifier(config.identify) if config.identify is not None else None
        self._last: tuple[RoverSnapshot, str] | None = None  # the world's state before the last action, and it
        self.previous: Pose | None = None
        self.decisions: list[Decision] = []

    # ---- one decision ----
    def __call__(self, rover: Rover) -> str:
        t0 = time.perf_counter()
        self.sense(rover)
        if self._kept:
            action = self._kept.pop(0)
            self.decisions.append(Decision(time.perf_counter() - t0, "kept"))
        else:
            path, decision = self._plan(rover, t0)
            action = path[0] if path else self._tree_action(rover, self.previous)
            self._kept = path[1 : self.config.act_k]
            self.decisions.append(replace(decision, wall_s=time.perf_counter() - t0))
        self.previous = rover.pose()
        if self._identifier is not None:
            self._last = (rover.snapshot(), action)
        return action

    def sense(self, rover: Rover) -> int:
        """Fuse one frame of the rover's imager into the map, placed with the tracked pose; the returns counted."""
        frame = self._imager.capture(self._rng)
        position, rot = tracked_chassis_pose(rover)
        return fuse_frame(self.map, frame, position, rot)

    def model_rover(self, rover: Rover) -> Rover:
        """A rover on the map's field (the nominal physics), in the world rover's current state."""
        config = rover.config
        if self.config.model_timestep_s is not None:
            config = replace(config, scene=replace(config.scene, timestep_s=self.config.model_timestep_s))
        model = Rover(
            self.map.to_field(self.config.unknown), config, replace(self.config.model_world, actuation_noise=0.0)
        )
        model.restore(rover.snapshot())  # the same robot, so the same state layout: its own state, not the field
        return model

    def goal_x_m(self, rover: Rover) -> float:
        """The farthest x ahead the map supports: the far edge of the last mapped row of the corridor ahead, or the
        field's goal line once every row ahead is mapped; at most ``horizon_m`` ahead."""
        cfg, fp = self.config, self.footprint
        pose = rover.pose()
        w = fp.post_width_m
        across = (np.arange(fp.cols) + 0.5) * w - fp.width_m / 2
        corridor = np.abs(across - pose.y_m) <= cfg.corridor_m / 2
        if not corridor.any():
            corridor[int(np.argmin(np.abs(across - pose.y_m)))] = True
        mapped = self.map.known[:, corridor].mean(axis=1) >= cfg.min_known_share
        row = max(0, math.floor(pose.x_m / w))
        while row < fp.rows and mapped[row]:
            row += 1
        # Every row ahead mapped: beyond the field is the surveyed floor, so the map supports the goal line (a goal
        # one post past the rover instead crept ahead of it, and the rover wandered off the side short of the line).
        mapped_x = rover.goal_x_m if row >= fp.rows else max(row * w, pose.x_m + w)
        return min(mapped_x, pose.x_m + cfg.horizon_m, rover.goal_x_m)

    def _plan(self, rover: Rover, t0: float) -> tuple[list[str], Decision]:
        """The path to act on (empty: none survives in the model) and what finding it cost (``t0``: when the
        decision began, for the deadline)."""
        model = self.model_rover(rover)
        if self._identifier is not None and self._last is not None:
            self._identifier.update(model, *self._last, tracked=rover.pose(), attitude=rover.attitude())
            model.restore(rover.snapshot())
        goal_x = self.goal_x_m(rover)
        dived, dive_actions = self._dive(model, goal_x) if self.config.prior == "dive" else (None, 0)
        if dived is not None:
            return dived, Decision(0.0, "dive", "found", 0, dive_actions, goal_x)
        prior = self._tree_action if self._tree is not None else None
        found = self._instructor.search(
            model, start=model.snapshot(), goal_x_m=goal_x, prior=prior,
            prior_discount=self.config.prior_discount, previous=self.previous,
            deadline_s=None if self.config.deadline_s is None else t0 + self.config.deadline_s,
        )  # fmt: skip
        path = list(found.actions if found.found else found.partial_actions)
        simulated = dive_actions + found.simulated_actions
        return path, Decision(0.0, "search", found.status, found.expanded, simulated, goal_x)

    def _dive(self, model: Rover, goal_x: float) -> tuple[list[str] | None, int]:
        """Follow the tree in the model: its actions if they reach the local goal without failing (else None), and
        the actions simulated. The model is left where it started."""
        if self._tree is None:
            return None, 0
        start, previous, actions = model.snapshot(), self.previous, []
        reached, looked = False, 0
        for _ in range(self.config.dive_actions):
            action = self._tree_action(model, previous)
            previous = model.pose()
            outcome = model.apply(action)
            actions.append(action)
            if outcome.failed:
                break
            if outcome.success or outcome.pose.x_m >= goal_x:
                reached, looked = (True, 0) if outcome.success else survives(model, self.config.goal_lookahead)
                break
        model.restore(start)
        return (actions if reached else None), len(actions) + looked

    def _tree_action(self, rover: Rover, previous: Pose | None) -> str:
        """The tree's action in the rover's state (a model's: it senses the envisaged terrain as it would the
        world's); forward without a tree."""
        if self._tree is None:
            return "forward"
        return self._tree.predict_one(sense(rover, self._extractor, previous))

    # ---- the figures a run reports ----
    def figures(self) -> dict[str, Any]:
        """JSON-able figures of the run: decision times (each, for percentiles over many runs), how each plan was
        found, A* expansions and simulated actions per planning decision, and the map's."""
        if not self.decisions:
            return {}
        planned = [d for d in self.decisions if d.how != "kept"]
        wall_ms = [round(1e3 * d.wall_s, 2) for d in self.decisions]
        return {
            "decisions": len(self.decisions),
            "decision_ms": wall_ms,
            "decision_ms_median": round(float(np.median(wall_ms)), 2),
            "dives": sum(d.how == "dive" for d in planned),
            "searches": sum(d.how == "search" for d in planned),
            "searches_found": sum(d.how == "search" and d.status == "found" for d in planned),
            "expanded": [d.expanded for d in planned],
            "simulated_actions": [d.simulated_actions for d in planned],
            **{f"map_{k}": v for k, v in self.map.figures().items()},
            **({"identified": self._identifier.best.to_json()} if self._identifier is not None else {}),
        }
