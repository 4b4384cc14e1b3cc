"""The learners a gait attempt can use, by name, each driving trials through the one ``SearchSpace`` interface.

- ``hill-climb``: the paper's Algorithm 2 (:func:`planlearn.gait.learning.hillclimb.hill_climb`, unchanged).
- ``random``: uniform feasible points of the space (``sample_feasible``), independent of the trials so far.
- ``cma-es``: the ``cma`` package's CMA-ES in the space's bounds, scaled to the unit cube.
- ``tpe``: optuna's TPESampler; ``gp``: optuna's GPSampler (it needs torch).
- ``tpe-centred``: the same TPE, its startup trials drawn near the space's centre (below);
  :data:`DEFAULT_OPTIMIZER`, the best measured.

Every learner gets the same protocol: a trial is one ``evaluate`` (one run of the plan controller), the attempt
stops at the first success or after ``max_trials``, and the seed fixes every random choice (same seed, same
attempt). The random generator is ``default_rng([seed, 0])`` for every learner, the one ``gait experiment`` gives
the hill climber, so the hill climber's attempts here are the experiment's, and ``random``'s first point is the
hill climber's first point.

**Feasibility.** The box spaces need only the bounds, which every library honours (CMA-ES through its own bound
transformation). The constrained space is a polytope inside its bounds; a library's candidate outside it is
*rejected and re-drawn* from the learner's current distribution without costing a trial, which is what the hill
climber does with its perturbations. We chose rejection over repair (projecting onto the polytope) because a
projection piles candidates onto the faces, where the plan's strict inequalities are met only by their margin
and the gait is at its least stable, and because telling CMA-ES a repaired point it did not sample biases its
update; rejection keeps each learner's distribution, conditioned on feasibility. It is cheap here: a large share of
the constrained space's bounding box is feasible. After ``MAX_REDRAWS`` rejections in a row the candidate is a
uniform feasible point (counted in ``Trial.redraws``) so that a learner stuck outside the polytope cannot hang.
The GP is the exception: told only that a rejected candidate failed, it proposes the same point again (refitting
each time, an attempt can take over half an hour), so on a polytope it searches the unit cube of
:class:`~planlearn.gait.planning.cube_map.CubeMap`, where every point is feasible.

**The centre.** A point deep inside the constrained space meets every inequality of the plan (a stability
precondition, an ordering of angles) with room to spare, so a gait there tolerates the robot's errors; a uniform
point is most often near a face (in 7 dimensions most of the volume is), where it meets some of them only just.
On the biped, uniform points nearest the centroid walk several times as often as the rest (the gait benchmarks give
the figures). ``tpe-centred`` therefore asks first the space's centroid (the mean of uniform feasible points), then
``CENTRED_STARTUP - 1`` uniform points of the space shrunk about it by ``CENTRED_SHRINK`` (``c + s (u - c)``: a
homothety about an interior point keeps a convex space inside itself, so every one is feasible), and only then lets
TPE search the whole space, told of every trial. Its generators are the attempt's: the centre's draws come from
``default_rng([seed, 2])``, apart from the stream the other learners share. Given a start point (``--init-from``:
a gait learned on another robot) it centres the startup on that point instead.
"""

from __future__ import annotations

import dataclasses
import importlib.util
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from planlearn.errors import MissingDependencyError, OptionError
from planlearn.gait.learning.hillclimb import (
    ClimbResult,
    HillClimbConfig,
    SearchSpace,
    Trial,
    TrialLog,
    TrialOutcome,
    hill_climb,
)

if TYPE_CHECKING:  # the command line reads the names here: the solvers load only when a learner runs
    from planlearn.gait.planning.cube_map import CubeMap

MAX_REDRAWS = 10_000
CENTROID_SAMPLES = 2000  # the centroid's standard error is about 1 % of each parameter's width
CENTRED_STARTUP = 10  # optuna's TPE starts from 10 independent trials by default; these are they
CENTRED_SHRINK = 0.3  # chosen against 0.5 on seeds no benchmark uses
Evaluate = Callable[[np.ndarray], TrialOutcome]
OnTrial = Callable[[Trial], None] | None


@dataclass(frozen=True)
class SearchSettings:
    """What every learner is given besides its space, trial function and seed."""

    max_trials: int = 150
    hill: HillClimbConfig = field(default_factory=HillClimbConfig)  # the hill climber's (its max_trials replaced)
    # The first trial's point (a feasible point of the space: e.g. the best learned on another robot, to transfer
    # it); None: each learner's own first point. Every learner starts there and goes on as it would.
    start: tuple[float, ...] | None = None

    def start_point(self, space: SearchSpace) -> np.ndarray | None:
        """``start`` as an array, checked against the space (one line naming the problem)."""
        if self.start is None:
            return None
        x = np.asarray(self.start, dtype=float)
        if x.shape != np.asarray(space.lower).shape or not space.is_feasible(x):
            raise OptionError(f"the start point ({len(x)} values) is not a feasible point of this search space")
        return x


class Proposer(Protocol):
    """An ask/tell learner: ``ask`` a feasible point (and how many candidates it rejected), ``tell`` its trial."""

    def ask(self) -> tuple[np.ndarray, int]: ...
    def tell(self, x: np.ndarray, outcome: TrialOutcome) -> None: ...


Optimizer = Callable[[SearchSpace, Evaluate, int, SearchSettings, OnTrial], ClimbResult]


def rng_of(seed: int) -> np.random.Generator:
    return np.random.default_rng([seed, 0])


def library_seed(rng: np.random.Generator) -> int:
    """A library's own seed drawn from the attempt's generator (positive: cma treats 0 as "from the clock")."""
    return int(rng.integers(1, 2**31 - 1))


def drive(
    space: SearchSpace, proposer: Proposer, evaluate: Evaluate, max_trials: int, on_trial: OnTrial
) -> ClimbResult:
    """Ask, run the trial, tell, until a trial succeeds or the budget is spent (the hill climber's protocol)."""
    log = TrialLog(on_trial)
    for _ in range(max_trials):
        x, redraws = proposer.ask()
        outcome = evaluate(x)
        log.add(x, outcome, redraws)
        if outcome.success:
            break
        proposer.tell(x, outcome)
    return log.result(_restarts(proposer))


def _restarts(proposer: Proposer) -> int:
    return int(getattr(proposer, "restarts", 0))  # only CMA-ES restarts


def _rejecting(space: SearchSpace, draw: Callable[[], np.ndarray], rng: np.random.Generator) -> tuple[np.ndarray, int]:
    """A feasible candidate of ``draw`` (rejections re-drawn), else after MAX_REDRAWS a uniform feasible point."""
    for redraws in range(MAX_REDRAWS):
        x = draw()
        if space.is_feasible(x):
            return x, redraws
    return space.sample_feasible(rng), MAX_REDRAWS


# ---- the learners -------------------------------------------------------------------------------------------
def _hill_climb(space: SearchSpace, evaluate: Evaluate, seed: int, s: SearchSettings, on_trial: OnTrial) -> ClimbResult:
    config = dataclasses.replace(s.hill, max_trials=s.max_trials)
    return hill_climb(space, evaluate, rng_of(seed), config, on_trial, start=s.start_point(space))


class _Uniform:
    def __init__(self, space: SearchSpace, rng: np.random.Generator, start: np.ndarray | None = None) -> None:
        self.space, self.rng, self.start = space, rng, start

    def ask(self) -> tuple[np.ndarray, int]:
        if self.start is not None:
            first, self.start = self.start, None
            return first, 0
        return np.asarray(self.space.sample_feasible(self.rng), dtype=float), 0

    def tell(self, x: np.ndarray, outcome: TrialOutcome) -> None:
        del x, outcome  # random search learns nothing


def _random(space: SearchSpace, evaluate: Evaluate, seed: int, s: SearchSettings, on_trial: OnTrial) -> ClimbResult:
    return drive(space, _Uniform(space, rng_of(seed), s.start_point(space)), evaluate, s.max_trials, on_trial)


class _CMA:
    """pycma in the unit cube (each parameter scaled by its bound width, so one step size fits all), started
    from a uniform feasible point with the library's default step (a quarter of each width); a generation is told
    once all its members have had their trial (fitness: minus the distance walked). When pycma's own termination
    criteria stop it (a collapsed step, flat fitness), it restarts from a fresh uniform feasible point. With a start
    point the first run is centred there and its first trial is the point itself."""

    def __init__(self, space: SearchSpace, rng: np.random.Generator, start: np.ndarray | None = None) -> None:
        self.space, self.rng = space, rng
        self.lower = np.asarray(space.lower, float)
        width = np.asarray(space.upper, float) - self.lower
        self.width = np.where(width > 0, width, 1.0)
        self.restarts = 0
        self.first = start  # asked first, as is, then told like any member of the first generation
        self._start(start)

    def _start(self, centre: np.ndarray | None = None) -> None:
        import cma  # type: ignore[import-untyped]  # pycma ships no type hints

        x0 = self.space.sample_feasible(self.rng) if centre is None else centre
        start = (np.asarray(x0, float) - self.lower) / self.width
        options = {"bounds": [0.0, 1.0], "seed": library_seed(self.rng), "verbose": -9, "verb_log": 0}
        self.es = cma.CMAEvolutionStrategy(np.clip(start, 0.0, 1.0), 0.25, options)
        self.told: list[tuple[np.ndarray, float]] = []
        self.last: tuple[np.ndarray, np.ndarray] | None = None

    def ask(self) -> tuple[np.ndarray, int]:
        if self.first is not None:  # told in CMA-ES's coordinates, as the uniform fallback is
            first, self.first = self.first, None
            return first, 0

        def draw() -> np.ndarray:
            u = np.asarray(self.es.ask(1)[0], float)  # pycma keeps every asked point for its tell
            x = self.lower + u * self.width
            self.last = (x, u)
            return x

        return _rejecting(self.space, draw, self.rng)

    def tell(self, x: np.ndarray, outcome: TrialOutcome) -> None:
        if self.last is None or self.last[0] is not x:  # the uniform fallback: told in CMA-ES's coordinates
            u = np.clip((x - self.lower) / self.width, 0.0, 1.0)
        else:
            u = self.last[1]
        self.told.append((u, -outcome.distance_m))
        if len(self.told) == self.es.popsize:
            self.es.tell([u for u, _ in self.told], [f for _, f in self.told])
            self.told = []
            if self.es.stop():
                self.restarts += 1
                self._start()


def _cma_es(space: SearchSpace, evaluate: Evaluate, seed: int, s: SearchSettings, on_trial: OnTrial) -> ClimbResult:
    return drive(space, _CMA(space, rng_of(seed), s.start_point(space)), evaluate, s.max_trials, on_trial)


class _Optuna:
    """An optuna study in memory, asked one trial at a time (``study.ask``/``study.tell``); a rejected candidate is
    told as failed, which the samplers leave out of their model. With a ``cube`` the study searches the unit cube
    that names the space's feasible points (:class:`~planlearn.gait.planning.cube_map.CubeMap`) and nothing is
    rejected."""

    def __init__(
        self,
        space: SearchSpace,
        rng: np.random.Generator,
        make_sampler: Callable[[int], Any],
        start: np.ndarray | None = None,
        cube: CubeMap | None = None,
        startup: Iterable[np.ndarray] = (),
    ) -> None:
        import optuna

        optuna.logging.set_verbosity(optuna.logging.ERROR)
        self.optuna, self.space, self.rng, self.cube = optuna, space, rng, cube
        self.study = optuna.create_study(direction="maximize", sampler=make_sampler(library_seed(rng)))
        dist = optuna.distributions.FloatDistribution
        self.distributions: dict[str, optuna.distributions.BaseDistribution] = {
            f"x{i:02d}": dist(float(lo), float(hi)) for i, (lo, hi) in enumerate(self._bounds())
        }
        self.trial: Any = None
        self.start = start
        # optuna asks enqueued trials first, in order, with exactly these values (in the cube: their images there)
        for x in ([] if start is None else [start]) + list(startup):
            u = x if cube is None else cube.cube(x)
            self.study.enqueue_trial(dict(zip(self.distributions, map(float, u), strict=True)))

    def _bounds(self) -> Iterable[tuple[float, float]]:
        if self.cube is not None:
            return [(0.0, 1.0)] * self.cube.dimension
        return zip(np.asarray(self.space.lower, float), np.asarray(self.space.upper, float), strict=True)

    def _asked(self) -> np.ndarray:
        self.trial = self.study.ask(self.distributions)
        return np.array([self.trial.params[k] for k in self.distributions])

    def ask(self) -> tuple[np.ndarray, int]:
        if self.cube is not None:
            u = self._asked()
            if self.start is not None:  # the start itself, not its image through the margin
                x, self.start = self.start, None
                return np.asarray(x, float), 0
            return self.cube.point(u), 0

        def draw() -> np.ndarray:
            if self.trial is not None:  # the previous candidate was rejected
                self.study.tell(self.trial, state=self.optuna.trial.TrialState.FAIL)
            return self._asked()

        return _rejecting(self.space, draw, self.rng)

    def tell(self, x: np.ndarray, outcome: TrialOutcome) -> None:
        self.study.tell(self.trial, outcome.distance_m)
        self.trial = None


def _tpe(space: SearchSpace, evaluate: Evaluate, seed: int, s: SearchSettings, on_trial: OnTrial) -> ClimbResult:
    import optuna

    proposer = _Optuna(space, rng_of(seed), lambda k: optuna.samplers.TPESampler(seed=k), s.start_point(space))
    return drive(space, proposer, evaluate, s.max_trials, on_trial)


def centroid(space: SearchSpace, rng: np.random.Generator, n: int = CENTROID_SAMPLES) -> np.ndarray:
    """The space's centre of mass, estimated as the mean of ``n`` uniform feasible points (inside a convex space:
    a convex combination of its points)."""
    return np.mean([space.sample_feasible(rng) for _ in range(n)], axis=0)


def centred_points(
    space: SearchSpace,
    rng: np.random.Generator,
    k: int = CENTRED_STARTUP,
    shrink: float = CENTRED_SHRINK,
    centre: np.ndarray | None = None,
) -> list[np.ndarray]:
    """The centroid (or ``centre``, a feasible point), then ``k - 1`` uniform points of the space shrunk about it by
    ``shrink``."""
    c = centroid(space, rng) if centre is None else np.asarray(centre, float)
    points = [c]
    for _ in range(k - 1):
        u = np.asarray(space.sample_feasible(rng), float)
        x = c + shrink * (u - c)
        points.append(x if space.is_feasible(x) else u)  # only a rounding at a face could make it infeasible
    return points


def _tpe_centred(
    space: SearchSpace, evaluate: Evaluate, seed: int, s: SearchSettings, on_trial: OnTrial
) -> ClimbResult:
    """With a start point (a gait learned elsewhere) the startup is centred on it instead: the start first, then
    points of the space shrunk about it, which is where a transferred gait's neighbours are."""
    import optuna

    start = s.start_point(space)
    startup = centred_points(space, np.random.default_rng([seed, 2]), centre=start)
    if start is not None:
        startup = startup[1:]  # the start is asked first as every learner's start is
    proposer = _Optuna(space, rng_of(seed), lambda k: optuna.samplers.TPESampler(seed=k), start, startup=startup)
    return drive(space, proposer, evaluate, s.max_trials, on_trial)


def _gp(space: SearchSpace, evaluate: Evaluate, seed: int, s: SearchSettings, on_trial: OnTrial) -> ClimbResult:
    """optuna's GPSampler; on a polytope (not a box) in its cube, since a GP told only that a rejected candidate
    failed proposes it again, refitting each time (two attempts ran over half an hour that way)."""
    import optuna

    from planlearn.gait.planning.cube_map import CubeMap
    from planlearn.gait.planning.parameter_space import ParameterSpace

    cube = CubeMap(space) if isinstance(space, ParameterSpace) and not space.is_box else None
    proposer = _Optuna(space, rng_of(seed), lambda k: optuna.samplers.GPSampler(seed=k), s.start_point(space), cube)
    return drive(space, proposer, evaluate, s.max_trials, on_trial)


OPTIMIZERS: Mapping[str, Optimizer] = MappingProxyType(
    {
        "hill-climb": _hill_climb,
        "random": _random,
        "cma-es": _cma_es,
        "tpe": _tpe,
        "gp": _gp,
        "tpe-centred": _tpe_centred,
    }
)
"""The learners by name: ``hill-climb`` (the paper's), ``random``, ``cma-es``, ``tpe``, ``gp`` and ``tpe-centred``."""
DEFAULT_OPTIMIZER = "tpe-centred"
"""The default learner of ``gait learn`` and ``gait experiment``: of the learners that need nothing optional, the one
that needs the fewest trials on the nominal and the perturbed robot (the gait-compare and gait-robust benchmarks give
the figures). The paper's hill climber stays by name."""
# the packages each learner needs beyond planlearn's own (checked before any trial)
NEEDS: Mapping[str, tuple[str, ...]] = MappingProxyType(
    {"cma-es": ("cma",), "tpe": ("optuna",), "gp": ("optuna", "torch"), "tpe-centred": ("optuna",)}
)
_INSTALL = {"torch": "pip install 'planlearn[rl]' (or pip install torch)"}


def check_optimizers(names: Iterable[str]) -> None:
    """Refuse an unknown learner, or one whose package is missing, in one line (before any work)."""
    names = list(names)
    unknown = [n for n in names if n not in OPTIMIZERS]
    if unknown:
        raise OptionError(f"unknown optimiser {', '.join(unknown)}; known: {', '.join(OPTIMIZERS)}")
    for name in names:
        for package in NEEDS.get(name, ()):
            if importlib.util.find_spec(package) is None:
                how = _INSTALL.get(package, f"pip install {package}")
                raise MissingDependencyError(f"the {name} optimiser needs {package}, which is not installed: {how}")


def run_optimizer(
    name: str, space: SearchSpace, evaluate: Evaluate, seed: int, settings: SearchSettings, on_trial: OnTrial = None
) -> ClimbResult:
    """One attempt of a learner: trials until the first success or ``settings.max_trials``.

    Args:
        name: the learner (``OPTIMIZERS``).
        space: the search space (its bounds and membership test).
        evaluate: one trial at a point of the space: runs the plan there and gives the outcome.
        seed: fixes every random choice (the same seed gives the same attempt).
        settings: the trial budget, the hill climber's settings and an optional start point.
        on_trial: called after each trial with its record.

    Returns:
        Whether a trial succeeded, how many ran, the best distance and point, and every trial.

    Raises:
        OptionError: an unknown learner, or a start point outside the space.
        MissingDependencyError: the learner's package is not installed.
    """
    check_optimizers([name])
    return OPTIMIZERS[name](space, evaluate, seed, settings, on_trial)
