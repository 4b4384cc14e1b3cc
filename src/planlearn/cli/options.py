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
from typing import Any

from planlearn.cli.argtypes import (
    non_negative_float,
    non_negative_int,
    open_fraction,
    output_file,
    pattern_mix,
    positive_float,
    positive_int,
    post_width_m,
)
from planlearn.errors import MissingDependencyError, OptionError
from planlearn.parallel import (
    EXECUTOR_KINDS,
    RAY_MISSING,
    ExecutorSpec,
    check_reachable,
    ray_available,
    use_executor,
)
from planlearn.terrain.control.controllers import Controller, ControllerSettings, make_controller
from planlearn.terrain.control.envisage import PRIORS, EnvisageConfig
from planlearn.terrain.control.identification import IdentifyConfig
from planlearn.terrain.control.instructor import InstructorConfig
from planlearn.terrain.learning.features import FeatureConfig, feature_names
from planlearn.terrain.learning.learners import LEARNERS, SklearnTreeLearner
from planlearn.terrain.learning.trees import TreeModel, load_model
from planlearn.terrain.world.mapping import UNKNOWN_FILLS
from planlearn.terrain.world.patterns import PATTERNS
from planlearn.terrain.world.sources import FieldSource, PatternSpec, sources_from_files, sources_from_seeds
from planlearn.terrain.world.stepfield import CUBIC_UNITS, DEFAULT_POST_WIDTH_M, FieldConfig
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
            type=positive_int,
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
    p.add_argument("--pallets", type=positive_int, default=1, help="pallets in a row along the course")
    p.add_argument("--cubic", choices=sorted(CUBIC_UNITS), default="half", help="height unit: post width × 1 or ½")
    p.add_argument(
        "--max-units", type=positive_int, default=FieldConfig.max_units, help="tallest post, in height units"
    )
    p.add_argument("--post-width-m", type=post_width_m, default=DEFAULT_POST_WIDTH_M, help="post size (square), metres")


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
    config = FieldConfig(
        pallets=args.pallets, cubic=args.cubic, max_units=args.max_units, post_width_m=args.post_width_m
    )
    try:
        config.check()
    except ValueError as exc:
        raise OptionError(f"--pallets, --cubic, --max-units and --post-width-m: {exc}") from None
    return config


def seeded_sources(args: argparse.Namespace, count: int, seed: int) -> list[FieldSource]:
    """``count`` generated fields from seed ``seed`` on, of the parsed field options (``--pattern`` or a mix)."""
    return sources_from_seeds(count, seed, pattern_spec(args), field_config(args))


def add_source_options(p: argparse.ArgumentParser) -> None:
    """Fields from CSV files (``--fields``) or generated on the fly (``--count N --seed S`` + field options)."""
    p.add_argument("--fields", nargs="+", metavar="CSV", help="step-field CSVs")
    p.add_argument("--count", type=positive_int, help="generate this many fields instead, seeds SEED … SEED+COUNT-1")
    p.add_argument("--seed", type=non_negative_int, default=0, help="first seed of generated fields")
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
def add_instructor_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--budget", type=positive_int, default=InstructorConfig.budget, help="A* node expansions per field")
    p.add_argument(
        "--weight", type=non_negative_float, default=InstructorConfig.weight, help="heuristic weight (1: plain A*)"
    )
    p.add_argument("--workers", type=positive_int, default=2, help="parallel processes (fields run in parallel)")


def instructor_config(args: argparse.Namespace) -> InstructorConfig:
    return InstructorConfig(budget=args.budget, weight=args.weight)


# ---- the envisaging rover ----------------------------------------------------------------------------------------
_ENVISAGE = EnvisageConfig()


def add_envisage_options(p: argparse.ArgumentParser) -> None:
    """The envisaging rover's settings (``--controllers … envisage``; docs/terrain.md, "Envisaging")."""
    g = p.add_argument_group("envisage", "the envisaging rover (used when it is one of the controllers)")
    g.add_argument("--envisage-budget", type=positive_int, default=_ENVISAGE.budget, metavar="N",
                   help=f"--no-envisage-lazy: A* expansions per decision (default {_ENVISAGE.budget})")  # fmt: skip
    g.add_argument("--envisage-lazy", action=argparse.BooleanOptionalAction, default=_ENVISAGE.lazy,
                   help="deferred A*: simulate an action only when its estimated child comes first "
                        f"(default: {'on' if _ENVISAGE.lazy else 'off'})")  # fmt: skip
    g.add_argument("--envisage-lazy-budget", type=positive_int, default=_ENVISAGE.lazy_budget, metavar="N",
                   help="--envisage-lazy: simulated actions per decision (default "
                        f"{_ENVISAGE.lazy_budget})")  # fmt: skip
    g.add_argument("--envisage-deadline-s", type=positive_float, default=None, metavar="S",
                   help="real time: no expansion after a decision has taken S seconds (default: none, the budget "
                        "alone, the same run on every machine)")  # fmt: skip
    g.add_argument("--envisage-horizon-m", type=positive_float, default=_ENVISAGE.horizon_m, metavar="M",
                   help=f"the local goal at most M ahead (default {_ENVISAGE.horizon_m:g})")  # fmt: skip
    g.add_argument("--envisage-unknown", choices=UNKNOWN_FILLS, default=_ENVISAGE.unknown,
                   help=f"what the model puts in unseen cells (default {_ENVISAGE.unknown})")  # fmt: skip
    g.add_argument("--envisage-prior", choices=PRIORS, default=_ENVISAGE.prior,
                   help=f"how the tree (--model) guides the search (default {_ENVISAGE.prior})")  # fmt: skip
    g.add_argument("--envisage-act-k", type=positive_int, default=_ENVISAGE.act_k, metavar="K",
                   help=f"actions of each plan driven before planning again (default {_ENVISAGE.act_k})")  # fmt: skip
    g.add_argument("--envisage-goal-lookahead", type=non_negative_int, default=_ENVISAGE.goal_lookahead, metavar="N",
                   help="a local goal counts only where some N further actions survive in the model (default "
                        f"{_ENVISAGE.goal_lookahead}; 0: reaching it is enough)")  # fmt: skip
    g.add_argument("--envisage-partial-side-margin-m", type=non_negative_float, default=_ENVISAGE.partial_side_margin_m,
                   metavar="M", help="a budget-exhausted search's anytime path stops M inside the sides if it can "
                                     f"(default {_ENVISAGE.partial_side_margin_m:g}; 0: anywhere)")  # fmt: skip
    g.add_argument("--envisage-partial-side-heading", action=argparse.BooleanOptionalAction,
                   default=_ENVISAGE.partial_side_heading,
                   help="... and after the states it can reach, those whose heading would take them there "
                        f"(default: {'on' if _ENVISAGE.partial_side_heading else 'off'})")  # fmt: skip
    g.add_argument("--envisage-carve", action=argparse.BooleanOptionalAction, default=_ENVISAGE.map.carve,
                   help="cap the model's unseen cells at the heights the imager's rays flew over them")  # fmt: skip
    g.add_argument("--envisage-identify", action=argparse.BooleanOptionalAction,
                   default=_ENVISAGE.identify is not None,
                   help="learn the world's friction and mass from the rover's motion and plan with them")  # fmt: skip


def envisage_config(args: argparse.Namespace) -> EnvisageConfig:
    identify = (_ENVISAGE.identify or IdentifyConfig()) if args.envisage_identify else None
    return replace(
        _ENVISAGE, budget=args.envisage_budget, deadline_s=args.envisage_deadline_s, horizon_m=args.envisage_horizon_m,
        unknown=args.envisage_unknown, prior=args.envisage_prior, act_k=args.envisage_act_k, identify=identify,
        goal_lookahead=args.envisage_goal_lookahead, map=replace(_ENVISAGE.map, carve=args.envisage_carve),
        partial_side_margin_m=args.envisage_partial_side_margin_m, lazy=args.envisage_lazy,
        lazy_budget=args.envisage_lazy_budget, partial_side_heading=args.envisage_partial_side_heading,
    )  # fmt: skip


# ---- tree learners ---------------------------------------------------------------------------------------------
def add_learner_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--learner", choices=list(LEARNERS), default="sklearn", help="scikit-learn tree or Weka's J48")
    p.add_argument("--min-samples-leaf", type=positive_int, default=SklearnTreeLearner.min_samples_leaf,
                   help="sklearn: examples per leaf at least (J48: -M)")  # fmt: skip
    p.add_argument("--ccp-alpha", type=non_negative_float, default=SklearnTreeLearner.ccp_alpha,
                   help="sklearn: cost-complexity pruning strength")  # fmt: skip
    p.add_argument("--confidence", type=open_fraction, default=0.25, help="J48: pruning confidence (-C)")


def learner_params(args: argparse.Namespace) -> tuple[str, dict[str, Any]]:
    """The learner's name and hyperparameters (``LEARNERS[name](**params)`` builds it)."""
    if args.learner == "j48":
        return "j48", {"confidence": args.confidence, "min_instances": args.min_samples_leaf}
    return "sklearn", {"min_samples_leaf": args.min_samples_leaf, "ccp_alpha": args.ccp_alpha}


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


def load_tree(path: str | None) -> TreeModel | None:
    """The ``--model`` a command drives (``None`` without one), checked against the features the rover senses —
    before any work, instead of failing in every worker."""
    if path is None:
        return None
    model = load_model(path)
    model.require_features(feature_names(FeatureConfig()), path)
    return model


# ---- videos ----------------------------------------------------------------------------------------------------
_VIDEO_HELP = "write a video of the run here (.mp4 or .gif; headless machines render with EGL or OSMesa)"


def add_video_config_options(p: argparse.ArgumentParser) -> None:
    """``--video-size WxH``, ``--video-fps``, ``--no-shadows``, ``--no-caption``."""
    p.add_argument("--video-size", default="640x480", metavar="WxH", help="frame size (default 640x480)")
    p.add_argument(
        "--video-fps", type=positive_float, default=None, help="frames per simulated second (30 mp4, 20 gif)"
    )
    p.add_argument("--no-shadows", action="store_true", help="faster frames without shadows")
    p.add_argument("--no-caption", action="store_true", help="no time/action caption on the frames")


def add_video_option(p: argparse.ArgumentParser) -> None:
    """``--video PATH`` and the frame options, for ``gait learn``, ``gait experiment`` and ``terrain evaluate``."""
    p.add_argument("--video", default=None, metavar="PATH", type=output_file, help=_VIDEO_HELP)
    add_video_config_options(p)


def video_config(args: argparse.Namespace) -> VideoConfig:
    try:
        w, h = (int(v) for v in str(args.video_size).lower().split("x"))
    except ValueError:
        raise OptionError(f"--video-size must look like 640x480, got {args.video_size!r}") from None
    try:
        return VideoConfig(width=w, height=h, fps=args.video_fps, shadows=not args.no_shadows,
                           caption=not args.no_caption)  # fmt: skip
    except ValueError as exc:
        raise OptionError(str(exc)) from None
