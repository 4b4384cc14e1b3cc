"""``planlearn terrain …``: generate, calibrate, export-scene, instruct, train, dagger, evaluate and video.

The commands that fan fields out (calibrate, instruct, dagger, evaluate) take ``--executor/--address`` too.
"""

from __future__ import annotations

import argparse
from dataclasses import replace
from pathlib import Path

from planlearn.cli.argtypes import (
    actions,
    expansions,
    field_count,
    field_limit,
    folds,
    output_dir,
    output_file,
    post_width_m,
    seed,
    workers,
)
from planlearn.cli.config_options import ConfigOptions, add_config_options, config_from_args
from planlearn.cli.gait import say_video
from planlearn.cli.options import (
    MODEL_HELP,
    SHIPPED_MODEL,
    add_envisage_options,
    add_executor_options,
    add_field_options,
    add_instructor_options,
    add_learner_options,
    add_source_options,
    add_video_config_options,
    add_video_option,
    add_world_options,
    controller_settings,
    field_config,
    instructor_config,
    learner_params,
    named_controllers,
    pattern_spec,
    seeded_sources,
    sources,
    video_config,
    with_executor,
    world_config,
)
from planlearn.cli.terrain_experiment import add_experiment_parser
from planlearn.cli.terrain_oracle import add_oracle_parser, oracle_verdicts
from planlearn.errors import OptionError, exit_code, interruption
from planlearn.terrain.cloning.collect import log_path
from planlearn.terrain.cloning.dagger import DaggerConfig, dagger
from planlearn.terrain.control.controllers import CONTROLLERS, DEFAULT_CONTROLLERS, Controller
from planlearn.terrain.control.instructor import InstructorConfig
from planlearn.terrain.control.policies import NoPathError
from planlearn.terrain.learning.examples import read_example_sets
from planlearn.terrain.learning.learners import LEARNERS
from planlearn.terrain.learning.trees import format_rules, save_model
from planlearn.terrain.learning.validation import cross_validate, train_summary
from planlearn.terrain.world.physics import WorldPhysics
from planlearn.terrain.world.scene import export_scene
from planlearn.terrain.world.sources import FieldSource, sources_from_files
from planlearn.terrain.world.stepfield import DEFAULT_POST_WIDTH_M, read_csv, write_csv

# The pipeline (search, DAgger, evaluation) and the figures and films load in the handlers that use them, so
# `planlearn --help` stays quick.


def cmd_generate(args: argparse.Namespace) -> int:
    field = seeded_sources(args, 1, args.seed)[0].load()
    write_csv(field, args.out)
    print(f"{args.out}: {field.rows} × {field.cols} posts, {field.length_m:.2f} m × {field.width_m:.2f} m, "
          f"heights {field.heights_m.min():.2f}–{field.heights_m.max():.2f} m")  # fmt: skip
    return 0


def cmd_calibrate(args: argparse.Namespace) -> int:
    from planlearn.terrain.control.calibration import calibrate, jobs_from_seeds, summarize

    jobs = jobs_from_seeds(args.count, args.seed, pattern_spec(args), field_config(args), args.budget)
    print(summarize(calibrate(jobs, args.workers)))
    return 0


def cmd_export_scene(args: argparse.Namespace) -> int:
    path = export_scene(read_csv(args.field, args.post_width_m), args.out)
    print(f"{path}: open with `python -m mujoco.viewer --mjcf {path}`")
    return 0


def cmd_instruct(args: argparse.Namespace) -> int:
    from planlearn.terrain.cloning.instruct import instruct

    todo = sources(args)
    try:
        s = instruct(todo, args.out, instructor_config(args), workers=args.workers, progress=not args.quiet,
                     max_fields=args.max_fields)  # fmt: skip
    except KeyboardInterrupt as exc:
        print(
            f"\ninterrupted ({interruption(exc)}): finished fields are in {args.out}"
            "; run the same command again to resume"
        )
        return exit_code(exc)
    print(f"{args.out}: {s.ran} fields searched ({s.skipped} of {s.fields} already done), paths found on {s.found}, "
          f"{s.examples} examples written; per-field log {log_path(args.out)}")  # fmt: skip
    if s.not_exact:
        print(f"warning: the replay differed from the search on {', '.join(s.not_exact)}")
        return 1
    return 0


def cmd_train(args: argparse.Namespace) -> int:
    data = read_example_sets(args.data)
    name, params = learner_params(args)
    model = LEARNERS[name](**params).fit(data.X, data.y, data.feature_names).model_
    save_model(model, args.out)
    if not args.quiet:
        print(format_rules(model))
        print()
    cv = cross_validate(data, lambda: LEARNERS[name](**params), folds=args.cv) if args.cv > 1 else None
    print(train_summary(model, data, cv))
    print(f"model written to {args.out}")
    return 0


DAGGER_OPTIONS = ConfigOptions(
    DaggerConfig, names={"states_per_run": "states", "path_labels": "labels", "seed": "state-seed"},
    nested={"query": ConfigOptions(InstructorConfig, prefix="query-", names={"budget": "budget", "weight": "weight"})},
    title="DAgger: the rounds, the states labelled, the labelling search",
)  # fmt: skip


def cmd_dagger(args: argparse.Namespace) -> int:
    config: DaggerConfig = config_from_args(args, DAGGER_OPTIONS)
    rounds = [seeded_sources(args, args.count, args.seed + r * args.count) for r in range(args.rounds)]
    learner, params = learner_params(args)
    try:
        model, history = dagger(args.data, args.dagger_out, rounds, learner, params, config, workers=args.workers,
                                progress=not args.quiet)  # fmt: skip
    except KeyboardInterrupt as exc:
        print(
            f"\ninterrupted ({interruption(exc)}): labelled fields are in {args.dagger_out}"
            "; run the same command again to resume"
        )
        return exit_code(exc)
    save_model(model, args.out)
    if not args.quiet:
        print(format_rules(model))
    for h in history:
        print(f"round {h.round}: the tree of {h.model_leaves} leaves drove {args.count} fields; "
              f"{h.added} labelled examples added, {h.examples} in all")  # fmt: skip
    print(f"final tree: {model.n_leaves} leaves, depth {model.depth}; written to {args.out}")
    return 0


def cmd_evaluate(args: argparse.Namespace) -> int:
    from planlearn.terrain.control.evaluate import evaluate
    from planlearn.viz.terrain_plots import plot_evaluation
    from planlearn.viz.tree_plots import write_tree_plot

    world = world_physics(args)
    settings = controller_settings(args)
    names = args.controllers
    controllers = named_controllers(names, settings)
    todo = sources(args)
    verdicts = oracle_verdicts(args.oracle, todo) if args.oracle else None
    result = evaluate(todo, controllers, world=world, workers=args.workers, progress=not args.quiet)
    result = replace(result, model=args.model or SHIPPED_MODEL)
    print(result.table())
    if verdicts is not None:
        from planlearn.terrain.control.oracle import oracle_table

        print("\nagainst what the fields allow (" + args.oracle + "):\n" + oracle_table(result, verdicts))
    if args.json:
        result.save(args.json)
        print(f"per-field results in {args.json}")
        if not args.no_plots:
            # the paths recorded in the JSON are drawn as they are: nothing is re-run for the figures
            figures = plot_evaluation(result, args.json, max_fields=args.plot_fields or len(todo))
            if "tree" in names:
                figures.append(write_tree_plot(args.json, settings.model))  # results.json → results.tree.png
            print("figures: " + ", ".join(str(f) for f in figures))
    if args.video:
        film_evaluation(args, todo, controllers)  # last: without GL the results and figures are written first
    return 0


def world_physics(args: argparse.Namespace) -> WorldPhysics:
    """evaluate's world (the reality gap); a film is of the nominal world."""
    world = world_config(args)
    if args.video and not world.nominal:
        raise OptionError("--video films the nominal world: leave it out with --world-friction-scale, "
                          "--world-mass-scale or --actuation-noise")  # fmt: skip
    return world


def film_evaluation(args: argparse.Namespace, todo: list[FieldSource], controllers: list[Controller]) -> list[Path]:
    """After ``terrain evaluate``: film each controller on the first field, ``run.mp4`` → ``run.<controller>.mp4``."""
    from planlearn.viz.terrain_film import record_terrain_run

    if not todo:
        return []
    out, source = Path(args.video), todo[0]
    written = []
    for controller in controllers:
        path = out.with_name(f"{out.stem}.{controller.name}{out.suffix}")
        try:
            run = record_terrain_run(controller, source.load(), path, field_id=source.field_id,
                                     video=video_config(args))  # fmt: skip
        except NoPathError as exc:
            print(f"{path}: not written: {exc}")
            continue
        assert run.video is not None
        say_video(run.video, f"{controller.name} on {source.field_id}: {run.outcome.status.value}, "
                             f"{len(run.actions)} actions")  # fmt: skip
        written.append(run.video.path)
    return written


def cmd_video(args: argparse.Namespace) -> int:
    from planlearn.viz.terrain_film import record_terrain_run

    if args.field:
        (source,) = sources_from_files([args.field], args.post_width_m)
    else:
        (source,) = seeded_sources(args, 1, args.seed)
    (controller,) = named_controllers([args.controller], controller_settings(args))
    run = record_terrain_run(controller, source.load(), args.out, field_id=source.field_id,
                             max_actions=args.max_actions, video=video_config(args))  # fmt: skip
    assert run.video is not None
    say_video(run.video, f"{run.controller} on {source.field_id}: {run.outcome.status.value} after "
                         f"{len(run.actions)} actions, advanced {run.outcome.progress_m:.2f} m")  # fmt: skip
    if not run.replay_exact:
        print("warning: the filmed replay drifted from the rover's own run (the video may differ slightly)")
    return 0


def add_terrain_parser(sub: argparse._SubParsersAction) -> argparse._SubParsersAction:
    """Add the ``terrain`` commands to the top-level sub-parsers; returns terrain's own (interop adds more)."""
    terrain = sub.add_parser("terrain", help="rover on step fields (paper §2)").add_subparsers(
        dest="terrain", required=True
    )
    _add_field_commands(terrain)
    _add_learning_commands(terrain)
    _add_evaluation_commands(terrain)
    add_experiment_parser(terrain)
    return terrain


def _add_field_commands(terrain: argparse._SubParsersAction) -> None:
    """generate, calibrate, export-scene."""
    p = terrain.add_parser("generate", help="write a seeded NIST-style step field as CSV (heights in metres)")
    add_field_options(p)
    p.add_argument("--seed", type=seed, default=0, help="the field's seed")
    p.add_argument("--out", required=True, type=output_file, help="CSV file to write")
    p.set_defaults(handler=cmd_generate)

    p = terrain.add_parser("calibrate", help="always-forward failure rate (and a search's) on seeded fields")
    add_field_options(p)
    p.add_argument("--count", type=field_count, default=30, help="fields, seeds SEED … SEED+COUNT-1")
    p.add_argument("--seed", type=seed, default=0, help="first seed of the fields")
    p.add_argument("--budget", type=expansions, default=0, help="search expansions per field (0: forward only)")
    p.add_argument("--workers", type=workers, default=2, help="parallel processes (fields run in parallel)")
    add_executor_options(p, workers=False)
    p.set_defaults(handler=with_executor(cmd_calibrate))

    add_oracle_parser(terrain)

    p = terrain.add_parser("export-scene", help="write scene.xml + rover.xml of a field for MuJoCo's viewer")
    p.add_argument("field", help="step-field CSV")
    p.add_argument(
        "--post-width-m", type=post_width_m, default=DEFAULT_POST_WIDTH_M, help="the CSV's post size, metres"
    )
    p.add_argument("--out", required=True, type=output_dir, help="directory to write")
    p.set_defaults(handler=cmd_export_scene)


def _add_learning_commands(terrain: argparse._SubParsersAction) -> None:
    """instruct, train, dagger."""
    p = terrain.add_parser("instruct", help="A* instructor on fields, replayed into an examples CSV (resumable)")
    add_source_options(p)
    add_instructor_options(p)
    p.add_argument("--out", required=True, type=output_file, help="examples CSV (appended to; rerun to resume)")
    p.add_argument("--max-fields", type=field_count, default=None, help="stop after this many new fields")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    add_executor_options(p, workers=False)
    p.set_defaults(handler=with_executor(cmd_instruct))

    p = terrain.add_parser("train", help="learn a decision tree from examples; print its rules; save it as JSON")
    p.add_argument(
        "--data",
        required=True,
        nargs="+",
        metavar="CSV",
        help="examples CSVs from `terrain instruct` (and `terrain dagger`'s --dagger-out), as one set",
    )
    p.add_argument("--out", required=True, type=output_file, help="model JSON to write")
    add_learner_options(p)
    p.add_argument("--cv", type=folds, default=5, help="folds of field-grouped cross-validation (0: none)")
    p.add_argument("--quiet", action="store_true", help="do not print the rules")
    p.set_defaults(handler=cmd_train)

    p = terrain.add_parser("dagger", help="DAgger rounds: the tree drives, the instructor labels its states")
    p.add_argument("--data", required=True, nargs="+", metavar="CSV",
                   help="examples CSV from `terrain instruct` (the first round's data; several: one set, e.g. an "
                        "earlier `terrain dagger`'s --dagger-out too)")  # fmt: skip
    p.add_argument(
        "--dagger-out", required=True, type=output_file, help="CSV collecting the labelled examples (resumable)"
    )
    p.add_argument("--out", required=True, type=output_file, help="model JSON trained on everything")
    add_config_options(p, DAGGER_OPTIONS)
    p.add_argument("--count", type=field_count, default=60, help="fresh fields per round")
    p.add_argument("--seed", type=seed, default=20000, help="first seed; round r uses SEED + r·COUNT onwards")
    add_field_options(p)
    p.add_argument("--workers", type=workers, default=2, help="parallel processes (fields run in parallel)")
    add_learner_options(p)
    p.add_argument("--quiet", action="store_true", help="no progress bar, no rules printed")
    add_executor_options(p, workers=False)
    p.set_defaults(handler=with_executor(cmd_dagger))


def _add_evaluation_commands(terrain: argparse._SubParsersAction) -> None:
    """evaluate, video."""
    p = terrain.add_parser("evaluate", help="drive the tree closed loop beside the instructor, forward and random")
    p.add_argument("--model", default=None, help=MODEL_HELP)
    add_source_options(p)
    add_instructor_options(p)
    p.add_argument("--controllers", nargs="+", default=list(DEFAULT_CONTROLLERS), choices=list(CONTROLLERS),
                   help=f"default: {' '.join(DEFAULT_CONTROLLERS)}")  # fmt: skip
    p.add_argument("--random-seed", type=seed, default=0, help="seed of the random controller")
    add_envisage_options(p)
    add_world_options(p)
    p.add_argument("--json", type=output_file, help="write per-field results (each run's path and actions too) here")
    p.add_argument("--oracle", default=None, metavar="JSON", help="terrain oracle's verdicts of these fields: each "
                   "controller's share of the crossable fields, and the fields without a path")  # fmt: skip
    p.add_argument("--no-plots", action="store_true", help="no figures beside --json (summary, height maps, tree)")
    p.add_argument(
        "--plot-fields", type=field_limit, default=0, metavar="N", help="height maps of the first N fields only"
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    add_video_option(p)  # --video run.mp4: each controller on the first field, as run.<controller>.mp4
    add_executor_options(p, workers=False)
    p.set_defaults(handler=with_executor(cmd_evaluate))

    p = terrain.add_parser("video", help="film a controller driving the rover over a field to mp4/gif")
    p.add_argument("--out", required=True, type=output_file, help="video file (.mp4 or .gif)")
    p.add_argument("--field", default=None, metavar="CSV", help="step-field CSV (else generated: --pattern, --seed)")
    p.add_argument("--seed", type=seed, default=0, help="seed of the generated field")
    add_field_options(p)
    p.add_argument("--controller", default="instructor", choices=list(CONTROLLERS), help="the controller filmed")
    p.add_argument("--model", default=None, help=MODEL_HELP)
    p.add_argument("--random-seed", type=seed, default=0, help="seed of the random controller")
    p.add_argument("--max-actions", type=actions, default=None, help="stop after this many actions")
    add_instructor_options(p)
    add_envisage_options(p)
    add_video_config_options(p)
    p.set_defaults(handler=cmd_video)
