"""Options several commands share, each with the function that turns parsed arguments into the library's config.

Executors (``--executor/--address/--workers``), generated fields (``--pattern`` or ``--pattern-mix``, ``--pallets``,
…), field sources (``--fields`` or ``--count/--seed``), the instructor's search (``--budget/--weight``), the
envisaging rover (``--envisage-*``), tree
learners (``--learner`` and its hyperparameters) and videos (``--video``, ``--video-size`` …). A bad combination
exits with one line.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from dataclasses import replace

from planlearn.cli.argtypes import FIELD_TYPES, field_count, output_file, pattern_mix, seed
from planlearn.cli.argtypes import workers as worker_count  # add_executor_options has a `workers` of its own
from planlearn.cli.config_options import ConfigOptions, add_config_options, config_from_args
from planlearn.errors import MissingDependencyError, OptionError
from planlearn.formats import JsonObject
from planlearn.parallel import (
    EXECUTOR_KINDS,
    RAY_MISSING,
    ExecutorSpec,
    check_reachable,
    ray_available,
    use_executor,
)
from planlearn.terrain.control.controllers import Controller, ControllerSettings, make_controller
from planlearn.terrain.control.envisage import EnvisageConfig
from planlearn.terrain.control.instructor import InstructorConfig
from planlearn.terrain.learning import pretrained
from planlearn.terrain.learning.j48 import J48Learner
from planlearn.terrain.learning.learners import LEARNERS, SklearnTreeLearner
from planlearn.terrain.learning.trees import TreeModel
from planlearn.terrain.world.mapping import MapConfig
from planlearn.terrain.world.patterns import PATTERNS
from planlearn.terrain.world.physics import WorldPhysics
from planlearn.terrain.world.sources import FieldSource, PatternSpec, sources_from_files, sources_from_seeds
from planlearn.terrain.world.stepfield import FieldConfig
from planlearn.viz.video import VideoConfig

Handler = Callable[[argparse.Namespace], int]


# ---- executors -------------------------------------------------------------------------------------------------
def add_executor_options(parser: argparse.ArgumentParser, workers: bool = True, default_workers: int = 2) -> None:
    """``--executor {process,ray,serial} --address ADDR`` and (unless the parser has its own) ``--workers N``."""
    parser.add_argument(
        "--executor", choices=EXECUTOR_KINDS, default="process",
        help="where jobs run: local processes (default), a Ray cluster, or in this process",
    )  # fmt: skip
    parser.add_argument(
        "--address", default=None, metavar="ADDR",
        help="Ray cluster to join: 'auto' (this machine is a node), 'ray://HEAD:10001' (Ray Client) or HEAD:6379; "
        "without it --executor ray starts a local instance of --workers CPUs",
    )  # fmt: skip
    if workers:
        parser.add_argument(
            "--workers",
            type=worker_count,
            default=default_workers,
            help="parallel workers (local processes or Ray CPUs)",
        )


def executor_spec(args: argparse.Namespace) -> ExecutorSpec:
    """The spec of parsed ``add_executor_options`` arguments; a bad combination exits with a usage message."""
    try:
        spec = ExecutorSpec(args.executor, args.address)
    except ValueError as exc:
        raise OptionError(str(exc)) from None
    if spec.kind == "ray" and not ray_available():
        raise MissingDependencyError(RAY_MISSING)
    if spec.kind == "ray" and spec.address not in (None, "auto"):
        check_reachable(spec.address)  # before the command writes anything (the executor starts at the first job)
    return spec


def with_executor(handler: Handler) -> Handler:
    """A handler that runs ``handler`` under the executor its ``add_executor_options`` arguments name."""

    def run(args: argparse.Namespace) -> int:
        with use_executor(executor_spec(args)):
            return handler(args)

    run.__name__ = run.__qualname__ = getattr(handler, "__name__", "handler")
    run.__doc__ = handler.__doc__
    return run


# ---- fields ----------------------------------------------------------------------------------------------------
# --pattern's default, told from a --pattern the user gave (argparse assigns a non-string default as it is)
_DEFAULT_PATTERN = ["random"]


def add_field_options(p: argparse.ArgumentParser) -> None:
    """Options shared by every command that generates fields."""
    known = ", ".join(PATTERNS)
    p.add_argument(
        "--pattern", nargs="+", default=_DEFAULT_PATTERN, choices=sorted(PATTERNS), metavar="PATTERN",
        help=f"topography, one per pallet in turn (default random; known: {known})",
    )  # fmt: skip
    p.add_argument(
        "--pattern-mix", type=pattern_mix, default=None, metavar="P=W,…",
        help="draw each field's pattern (each pallet's, with --pallets) from these weights, e.g. "
        "random=4,rubble=3,valley=1: a fixed interleaving by seed, so a field keeps its pattern as --count grows",
    )  # fmt: skip
    add_config_options(p, FIELD_OPTIONS)


FIELD_OPTIONS = ConfigOptions(FieldConfig, types=FIELD_TYPES)


def pattern_spec(args: argparse.Namespace) -> PatternSpec:
    """The generated fields' pattern: one name, one per pallet in turn, or a ``--pattern-mix``."""
    if args.pattern_mix is not None:
        if args.pattern is not _DEFAULT_PATTERN:
            raise OptionError("give either --pattern or --pattern-mix, not both")
        mix: PatternSpec = args.pattern_mix
        return mix
    return args.pattern[0] if len(args.pattern) == 1 else tuple(args.pattern)


def field_config(args: argparse.Namespace) -> FieldConfig:
    """The generator's configuration, refused (naming the options) when its fields would pass the field limits."""
    config: FieldConfig = config_from_args(args, FIELD_OPTIONS)
    try:
        config.check()
    except ValueError as exc:
        raise OptionError(
            f"--pallets, --rows-per-pallet, --cols, --cubic, --max-units and --post-width-m: {exc}"
        ) from None
    return config


def seeded_sources(args: argparse.Namespace, count: int, seed: int) -> list[FieldSource]:
    """``count`` generated fields from seed ``seed`` on, of the parsed field options (``--pattern`` or a mix)."""
    return sources_from_seeds(count, seed, pattern_spec(args), field_config(args))


def add_source_options(p: argparse.ArgumentParser) -> None:
    """Fields from CSV files (``--fields``) or generated on the fly (``--count N --seed S`` + field options)."""
    p.add_argument("--fields", nargs="+", metavar="CSV", help="step-field CSVs")
    p.add_argument("--count", type=field_count, help="generate this many fields instead, seeds SEED … SEED+COUNT-1")
    p.add_argument("--seed", type=seed, default=0, help="first seed of generated fields")
    add_field_options(p)


def sources(args: argparse.Namespace) -> list[FieldSource]:
    if bool(args.fields) == (args.count is not None):
        raise OptionError("give either --fields F1.csv ... or --count N [--seed S]")
    if args.fields:
        if args.pattern_mix is not None:
            raise OptionError("--pattern-mix draws generated fields: give it with --count N, not --fields")
        files = sources_from_files(args.fields, args.post_width_m)
        for source in files:  # read once here, so that a bad file is refused before any work, not in a worker
            source.load()
        return files
    return seeded_sources(args, args.count, args.seed)


# ---- the instructor's search -----------------------------------------------------------------------------------
INSTRUCTOR_OPTIONS = ConfigOptions(
    InstructorConfig, prefix="instructor-", names={"budget": "budget", "weight": "weight"},
    title="the A* instructor's search",
)  # fmt: skip


def add_instructor_options(p: argparse.ArgumentParser) -> None:
    """The instructor's search, an option per field of :class:`InstructorConfig` (``--budget``, ``--weight``,
    ``--instructor-*``), and ``--workers``."""
    add_config_options(p, INSTRUCTOR_OPTIONS)
    p.add_argument("--workers", type=worker_count, default=2, help="parallel processes (fields run in parallel)")


def instructor_config(args: argparse.Namespace) -> InstructorConfig:
    config: InstructorConfig = config_from_args(args, INSTRUCTOR_OPTIONS)
    return config


# ---- the world's physics (a reality gap) ------------------------------------------------------------------------
WORLD_OPTIONS = ConfigOptions(
    WorldPhysics, prefix="world-", names={"actuation_noise": "actuation-noise"},
    title="the world: its physics may differ from the nominal model the planners search",
)  # fmt: skip


def add_world_options(p: argparse.ArgumentParser) -> None:
    """The world's physics, an option per field of :class:`WorldPhysics` (``--world-*``, ``--actuation-noise``)."""
    add_config_options(p, WORLD_OPTIONS)


def world_config(args: argparse.Namespace) -> WorldPhysics:
    world: WorldPhysics = config_from_args(args, WORLD_OPTIONS)
    return world


# ---- the envisaging rover ----------------------------------------------------------------------------------------
ENVISAGE_OPTIONS = ConfigOptions(
    EnvisageConfig, prefix="envisage-", omit=frozenset({"model_world", "imager"}),
    nested={"map": ConfigOptions(MapConfig, prefix="envisage-")}, switches=frozenset({"identify"}),
    title="envisage: the envisaging rover (used when it is one of the controllers)",
)  # fmt: skip


def add_envisage_options(p: argparse.ArgumentParser) -> None:
    """The envisaging rover's settings, an option per field of :class:`EnvisageConfig` (``--envisage-*``)."""
    add_config_options(p, ENVISAGE_OPTIONS)


def envisage_config(args: argparse.Namespace) -> EnvisageConfig:
    config: EnvisageConfig = config_from_args(args, ENVISAGE_OPTIONS)
    return config


# ---- tree learners ---------------------------------------------------------------------------------------------
SKLEARN_OPTIONS = ConfigOptions(
    SklearnTreeLearner, omit=frozenset({"max_depth", "class_weight", "random_state"}),
    title="the tree learner: scikit-learn's (--learner sklearn)",
)  # fmt: skip
# J48's -M is --min-samples-leaf, the option both learners share
J48_OPTIONS = ConfigOptions(
    J48Learner, omit=frozenset({"min_instances"}), title="the tree learner: Weka's J48 (--learner j48)"
)


def add_learner_options(p: argparse.ArgumentParser) -> None:
    """The tree learner (``--learner``) and an option per hyperparameter of each learner's class."""
    p.add_argument("--learner", choices=list(LEARNERS), default="sklearn", help="scikit-learn's tree or Weka's J48")
    add_config_options(p, SKLEARN_OPTIONS)
    add_config_options(p, J48_OPTIONS)


def learner_params(args: argparse.Namespace) -> tuple[str, JsonObject]:
    """The learner's name and hyperparameters (``LEARNERS[name](**params)`` builds it)."""
    sklearn: SklearnTreeLearner = config_from_args(args, SKLEARN_OPTIONS)
    if args.learner == "j48":
        j48: J48Learner = config_from_args(args, J48_OPTIONS, J48Learner(min_instances=sklearn.min_samples_leaf))
        return "j48", {"confidence": j48.confidence, "min_instances": j48.min_instances}
    return "sklearn", {"min_samples_leaf": sklearn.min_samples_leaf, "ccp_alpha": sklearn.ccp_alpha}


def controller_settings(args: argparse.Namespace) -> ControllerSettings:
    """What the named controllers are made with: the ``--model`` tree, the instructor's search, the envisaging
    rover's settings and the ``--random-seed``."""
    return ControllerSettings(model=load_tree(args.model), instructor=instructor_config(args),
                              envisage=envisage_config(args), seed=args.random_seed)  # fmt: skip


def named_controllers(names: list[str], settings: ControllerSettings) -> list[Controller]:
    """The controllers of ``--controllers``; ``tree`` needs ``--model`` (refused before any work, naming it)."""
    if "tree" in names and settings.model is None:
        raise OptionError("the tree controller needs a model: --model MODEL.json")
    return [make_controller(name, settings) for name in names]


def load_tree(path: str | None) -> TreeModel:
    """The ``--model`` a command drives (the tree that ships with planlearn without one), checked against the
    features the rover senses — before any work, instead of failing in every worker."""
    return pretrained.load_tree(path)


SHIPPED_MODEL = f"the shipped tree ({pretrained.PRETRAINED.name})"
MODEL_HELP = (
    "tree model JSON from `terrain train`, `dagger` or `experiment` (default: the tree that ships with planlearn)"
)


# ---- videos ----------------------------------------------------------------------------------------------------
_VIDEO_HELP = "write a video of the run here (.mp4 or .gif; headless machines render with EGL or OSMesa)"


# Every setting of VideoConfig is an option (--video-width, --video-fps, --shadows/--no-shadows, --caption/--no-caption,
# …); --video-size WxH gives the width and the height at once.
VIDEO_OPTIONS = ConfigOptions(VideoConfig, prefix="video-", names={"shadows": "shadows", "caption": "caption"})


def add_video_config_options(p: argparse.ArgumentParser) -> None:
    """``--video-size WxH`` and an option per field of :class:`VideoConfig` (``--video-*``, ``--no-shadows``,
    ``--no-caption``)."""
    size = f"{VideoConfig().width}x{VideoConfig().height}"
    p.add_argument("--video-size", default=None, metavar="WxH",
                   help=f"frame size in pixels: --video-width and --video-height at once (default {size})")  # fmt: skip
    add_config_options(p, VIDEO_OPTIONS)


def add_video_option(p: argparse.ArgumentParser) -> None:
    """``--video PATH`` and the frame options, for ``gait learn``, ``gait experiment`` and ``terrain evaluate``."""
    p.add_argument("--video", default=None, metavar="PATH", type=output_file, help=_VIDEO_HELP)
    add_video_config_options(p)


def video_config(args: argparse.Namespace) -> VideoConfig:
    """The video's settings; ``--video-size`` sets the width and the height."""
    config: VideoConfig = config_from_args(args, VIDEO_OPTIONS)
    if args.video_size is None:
        return config
    try:
        w, h = (int(v) for v in str(args.video_size).lower().split("x"))
    except ValueError:
        raise OptionError(f"--video-size must look like 640x480, got {args.video_size!r}") from None
    try:
        return replace(config, width=w, height=h)
    except ValueError as exc:
        raise OptionError(f"--video-size {args.video_size}: {exc}") from None
