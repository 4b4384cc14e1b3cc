"""Command-line pieces for videos, plots and the report; ``planlearn.cli`` wires them in.

Wiring (in ``planlearn.cli``)::

    def main(argv=None):
        from planlearn.viz.video import prefer_headless_gl
        prefer_headless_gl()            # before anything imports mujoco: MUJOCO_GL=egl when headless and unset
        ...
    # in build_parser, after the gait and terrain groups exist:
    from planlearn.viz.commands import add_viz_parsers
    add_viz_parsers(sub, gait=gait, terrain=terrain)   # gait video, terrain video, plot ..., report

    # --video on existing commands:
    add_video_option(p)                                  # on `gait learn`, `gait experiment`, `terrain evaluate`
    film_attempt(args, rec, _gait_config(args))          # at the end of cmd_gait_learn
    film_experiment(args, out, _gait_config(args))       # at the end of cmd_gait_experiment
    film_evaluation(args, sources(args), model)          # at the end of cmd_evaluate
"""

from __future__ import annotations

import argparse
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from planlearn.errors import InputError

if TYPE_CHECKING:
    from planlearn.gait.experiment import AttemptRecord, GaitConfig
    from planlearn.terrain.dataset import FieldSource
    from planlearn.terrain.tree import TreeModel

_VIDEO_HELP = "write a video of the run here (.mp4 or .gif; headless rendering: MUJOCO_GL=egl or osmesa)"


# ---- --video on existing commands --------------------------------------------------------------------------
def add_video_option(p: argparse.ArgumentParser) -> None:
    """``--video PATH`` and the frame options, for ``gait learn``, ``gait experiment`` and ``terrain evaluate``."""
    from planlearn.viz.video import add_video_config_options

    p.add_argument("--video", default=None, metavar="PATH", help=_VIDEO_HELP)
    add_video_config_options(p)


def film_attempt(args: argparse.Namespace, record: AttemptRecord, config: GaitConfig) -> Path | None:
    """After ``gait learn``: film the attempt's best parameters on its robot (the trial that scored best)."""
    if not getattr(args, "video", None):
        return None
    from planlearn.viz.filming import record_gait_trial
    from planlearn.viz.video import video_config

    filmed = record_gait_trial(
        args.video, record.best_params, seed=record.seed, config=config, video=video_config(args)
    )
    _say_video(
        filmed.video, f"best trial of seed {record.seed}: {filmed.outcome.distance_m:.3f} m, {filmed.outcome.reason}"
    )
    return filmed.video.path


def film_experiment(args: argparse.Namespace, result: Mapping[str, Any], config: GaitConfig) -> Path | None:
    """After ``gait experiment``: film the best attempt's best trial (a success in the fewest trials, else the
    longest walk)."""
    if not getattr(args, "video", None) or not result.get("attempts"):
        return None
    from planlearn.viz.filming import record_gait_trial
    from planlearn.viz.video import video_config

    best = _pick_attempt(result["attempts"], None, "experiment")
    filmed = record_gait_trial(
        args.video, best["best_params"], seed=int(best["seed"]), config=config, video=video_config(args)
    )
    _say_video(filmed.video, f"best attempt, seed {best['seed']}: {filmed.outcome.distance_m:.3f} m")
    return filmed.video.path


def film_evaluation(args: argparse.Namespace, sources: Sequence[FieldSource], model: TreeModel | None) -> list[Path]:
    """After ``terrain evaluate``: film each controller on the first field, ``run.mp4`` → ``run.<controller>.mp4``."""
    if not getattr(args, "video", None) or not sources:
        return []
    from planlearn.terrain.commands import instructor_config
    from planlearn.viz.filming import InstructorFailedError, record_terrain_run
    from planlearn.viz.video import video_config

    out = Path(args.video)
    source = sources[0]
    written = []
    for controller in args.controllers:
        if controller == "tree" and model is None:
            continue
        path = out.with_name(f"{out.stem}.{controller}{out.suffix}")
        try:
            run = record_terrain_run(
                source.load(),
                controller,
                path,
                model=model,
                instructor=instructor_config(args),
                seed=getattr(args, "random_seed", 0),
                field_id=source.field_id,
                video=video_config(args),
            )
        except InstructorFailedError as exc:
            print(f"{path}: not written: {exc}")
            continue
        assert run.video is not None
        _say_video(
            run.video, f"{controller} on {source.field_id}: {run.outcome.status.value}, {len(run.actions)} actions"
        )
        written.append(run.video.path)
    return written


def _say_video(info: Any, what: str) -> None:
    print(
        f"video {info.path}: {what}; {info.frames} frames {info.width}×{info.height} at {info.fps:g} fps "
        f"({info.duration_s:.1f} s), rendered at {info.render_fps:.0f} frames/s"
    )


# ---- planlearn gait video ----------------------------------------------------------------------------------
def gait_config_from_json(obj: Mapping[str, Any]) -> GaitConfig:
    """The ``GaitConfig`` an experiment JSON records (``"config"``), so its trials are replayed as run."""
    import dataclasses

    from planlearn.gait.experiment import GaitConfig
    from planlearn.gait.hillclimb import HillClimbConfig

    known = {f.name for f in dataclasses.fields(GaitConfig)}
    values = {k: v for k, v in obj.items() if k in known}
    if isinstance(values.get("hill"), Mapping):
        values["hill"] = HillClimbConfig(**values["hill"])
    return GaitConfig(**values)


def _pick_attempt(attempts: Sequence[Mapping[str, Any]], seed: int | None, where: str) -> Mapping[str, Any]:
    if not attempts:
        raise InputError(where, "holds no attempts")
    if seed is not None:
        for a in attempts:
            if int(a["seed"]) == seed:
                return a
        raise InputError(where, f"has no attempt with seed {seed}; seeds: {[a['seed'] for a in attempts]}")
    # the best: a success in the fewest trials, else the longest walk
    return min(attempts, key=lambda a: (not a["success"], a["trials"] if a["success"] else -a["best_distance_m"]))


def add_gait_video_options(p: argparse.ArgumentParser) -> None:
    from planlearn.viz.video import add_video_config_options

    p.add_argument("--out", required=True, help="video file (.mp4 or .gif)")
    p.add_argument(
        "--from",
        dest="source",
        default=None,
        metavar="JSON",
        help="an experiment JSON (films the best attempt, or --seed's) or a `gait learn --json` record; "
        "without it, the hand-tuned reference gait",
    )
    p.add_argument("--seed", type=int, default=None, help="the attempt (robot perturbation) to film")
    p.add_argument("--time-limit-s", type=float, default=None, help="stop the trial after this many seconds")
    add_video_config_options(p)


def cmd_gait_video(args: argparse.Namespace, config: GaitConfig | None = None) -> int:
    """``planlearn gait video``: one filmed trial. ``config`` (e.g. from the gait options) overrides the default;
    an experiment JSON's own config is used when ``--from`` names one."""
    import dataclasses

    from planlearn.gait.experiment import GaitConfig
    from planlearn.io import read_json
    from planlearn.viz.filming import record_gait_trial
    from planlearn.viz.video import video_config

    params: Mapping[str, float] | None = None
    seed = args.seed
    if args.source:
        obj = read_json(args.source)
        if isinstance(obj, dict) and isinstance(obj.get("attempts"), list):
            config = gait_config_from_json(obj.get("config", {}))
            attempt = _pick_attempt(obj["attempts"], seed, args.source)
        elif isinstance(obj, dict) and "best_params" in obj:
            attempt = obj
        else:
            raise InputError(args.source, "is neither a gait experiment JSON nor a `gait learn --json` record")
        params, seed = attempt["best_params"], int(attempt["seed"])
    config = config or GaitConfig()
    if args.time_limit_s is not None:
        config = dataclasses.replace(config, time_limit_s=args.time_limit_s)
    filmed = record_gait_trial(args.out, params, seed=seed or 0, config=config, video=video_config(args))
    what = "reference gait" if params is None else f"learned gait of seed {seed}"
    o = filmed.outcome
    _say_video(filmed.video, f"{what}: {o.distance_m:.3f} m in {o.sim_time_s:.1f} s, {o.reason}")
    return 0


# ---- planlearn terrain video -------------------------------------------------------------------------------
def add_terrain_video_options(p: argparse.ArgumentParser) -> None:
    from planlearn.terrain.commands import add_field_options, add_instructor_options
    from planlearn.viz.video import add_video_config_options

    p.add_argument("--out", required=True, help="video file (.mp4 or .gif)")
    p.add_argument("--field", default=None, metavar="CSV", help="step-field CSV (else generated: --pattern, --seed)")
    p.add_argument("--seed", type=int, default=0, help="seed of the generated field")
    add_field_options(p)
    p.add_argument("--controller", default="instructor", choices=["instructor", "tree", "always-forward", "random"])
    p.add_argument("--model", default=None, help="tree model JSON (for --controller tree)")
    p.add_argument("--random-seed", type=int, default=0, help="seed of the random controller")
    p.add_argument("--max-actions", type=int, default=None, help="stop after this many actions")
    add_instructor_options(p)
    add_video_config_options(p)


def cmd_terrain_video(args: argparse.Namespace) -> int:
    from planlearn.terrain.commands import field_config, instructor_config
    from planlearn.terrain.dataset import sources_from_files, sources_from_seeds
    from planlearn.terrain.tree import load_model
    from planlearn.viz.filming import record_terrain_run
    from planlearn.viz.video import video_config

    if args.field:
        (source,) = sources_from_files([args.field], args.post_width_m)
    else:
        (source,) = sources_from_seeds(1, args.seed, args.pattern[0], field_config(args))
    model = load_model(args.model) if args.model else None
    run = record_terrain_run(
        source.load(),
        args.controller,
        args.out,
        model=model,
        instructor=instructor_config(args),
        seed=args.random_seed,
        field_id=source.field_id,
        max_actions=args.max_actions,
        video=video_config(args),
    )
    assert run.video is not None
    _say_video(
        run.video,
        f"{run.controller} on {source.field_id}: {run.outcome.status.value} after "
        f"{len(run.actions)} actions, advanced {run.outcome.progress_m:.2f} m",
    )
    if not run.replay_exact:
        print("warning: the filmed replay drifted from the rover's own run (the video may differ slightly)")
    return 0


# ---- planlearn plot ... ------------------------------------------------------------------------------------
def cmd_plot_gait(args: argparse.Namespace) -> int:
    from planlearn.io import read_json
    from planlearn.viz.gait_plots import write_experiment_plots

    for p in write_experiment_plots(args.json, read_json(args.json)):
        print(p)
    return 0


def cmd_plot_evaluation(args: argparse.Namespace) -> int:
    from planlearn.io import read_json
    from planlearn.viz.terrain_plots import write_evaluation_plots

    for p in write_evaluation_plots(args.json, read_json(args.json), args.max_fields, trace=args.trace):
        print(p)
    return 0


def cmd_plot_tree(args: argparse.Namespace) -> int:
    from planlearn.viz.tree_plots import plot_tree

    depth = args.max_depth or None
    out = args.out or Path(args.model).with_suffix("").with_suffix(".tree.png")
    print(plot_tree(args.model, out, depth))
    return 0


def cmd_plot_field(args: argparse.Namespace) -> int:
    from planlearn.terrain.stepfield import read_csv
    from planlearn.terrain.tree import load_model
    from planlearn.viz.terrain_plots import plot_height_map, trace_paths

    field = read_csv(args.field)
    model = load_model(args.model) if args.model else None
    traced = trace_paths(field, args.controllers, model=model, field_id=args.field)
    out = args.out or str(Path(args.field).with_suffix(".map.png"))
    print(plot_height_map(field, out, traced.paths, outcomes=traced.outcomes, title=f"{args.field}: paths"))
    return 0


def cmd_plot_regions(args: argparse.Namespace) -> int:
    from planlearn.viz.terrain_plots import plot_region_layout

    print(plot_region_layout(args.out, args.seed))
    return 0


def add_plot_parser(sub: argparse._SubParsersAction) -> argparse._SubParsersAction:
    """``planlearn plot gait|evaluation|tree|field|regions``; returns the group's sub-parsers."""
    plot = sub.add_parser("plot", help="figures (PNG) from results").add_subparsers(dest="plot", required=True)
    p = plot.add_parser("gait", help="learning curves and trials histogram beside an experiment JSON")
    p.add_argument("json", help="`gait experiment --json` file")
    p.set_defaults(handler=cmd_plot_gait)

    p = plot.add_parser("evaluation", help="summary and height maps with paths beside an evaluate JSON")
    p.add_argument("json", help="`terrain evaluate --json` file")
    p.add_argument("--max-fields", type=int, default=4, help="height maps for at most this many fields")
    p.add_argument("--trace", action="store_true", help="re-run the controllers when the JSON has no paths")
    p.set_defaults(handler=cmd_plot_evaluation)

    p = plot.add_parser("tree", help="the learned tree as a figure (model.json → model.tree.png)")
    p.add_argument("model", help="`terrain train --out` model JSON")
    p.add_argument("--out", default=None, help="PNG to write")
    p.add_argument("--max-depth", type=int, default=5, help="draw deeper subtrees as their majority leaf (0: all)")
    p.set_defaults(handler=cmd_plot_tree)

    p = plot.add_parser("field", help="a field's height map with the controllers' paths (runs them)")
    p.add_argument("field", help="step-field CSV")
    p.add_argument("--controllers", nargs="+", default=["instructor", "tree"])
    p.add_argument("--model", default=None, help="tree model JSON (the tree is left out without it)")
    p.add_argument("--out", default=None, help="PNG to write (default FIELD.map.png)")
    p.set_defaults(handler=cmd_plot_field)

    from planlearn.terrain.figures import DEFAULT_OUT

    p = plot.add_parser("regions", help="the feature regions over one range image (Figure 2)")
    p.add_argument("--out", default=str(DEFAULT_OUT))
    p.add_argument("--seed", type=int, default=3, help="random field seen in the range image")
    p.set_defaults(handler=cmd_plot_regions)
    return plot


# ---- all of it -----------------------------------------------------------------------------------------------
def add_viz_parsers(
    sub: argparse._SubParsersAction,
    gait: argparse._SubParsersAction | None = None,
    terrain: argparse._SubParsersAction | None = None,
) -> None:
    """``gait video``, ``terrain video`` (when their groups are given), ``plot ...`` and ``report``."""
    from planlearn.viz.report import add_report_options, cmd_report

    if gait is not None:
        p = gait.add_parser("video", help="film one gait trial (the reference gait, or a learned one) to mp4/gif")
        add_gait_video_options(p)
        p.set_defaults(handler=cmd_gait_video)
    if terrain is not None:
        p = terrain.add_parser("video", help="film a controller driving the rover over a field to mp4/gif")
        add_terrain_video_options(p)
        p.set_defaults(handler=cmd_terrain_video)
    add_plot_parser(sub)
    p = sub.add_parser("report", help="one self-contained HTML page of a run directory's tables and figures")
    add_report_options(p)
    p.set_defaults(handler=cmd_report)
