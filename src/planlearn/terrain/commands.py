"""``planlearn terrain ...`` sub-commands: generate, calibrate, export-scene, instruct, train, dagger, evaluate.

``planlearn.cli`` wires them in with ``add_terrain_parser(sub)``; each handler returns an exit code.
"""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

from planlearn.terrain.patterns import PATTERNS
from planlearn.terrain.stepfield import CUBIC_UNITS, DEFAULT_POST_WIDTH_M, FieldConfig

if TYPE_CHECKING:  # the heavier modules load inside the handlers, so `planlearn --help` stays quick
    from planlearn.terrain.dataset import FieldSource
    from planlearn.terrain.instructor import InstructorConfig


def add_field_options(p: argparse.ArgumentParser) -> None:
    """Options shared by every command that generates fields."""
    known = ", ".join(PATTERNS)
    p.add_argument(
        "--pattern", nargs="+", default=["random"], choices=sorted(PATTERNS), metavar="PATTERN",
        help=f"topography, one per pallet in turn (default random; known: {known})",
    )  # fmt: skip
    p.add_argument("--pallets", type=int, default=1, help="pallets in a row along the course")
    p.add_argument("--cubic", choices=sorted(CUBIC_UNITS), default="half", help="height unit: post width × 1 or ½")
    p.add_argument("--max-units", type=int, default=FieldConfig.max_units, help="tallest post, in height units")
    p.add_argument("--post-width-m", type=float, default=DEFAULT_POST_WIDTH_M, help="post size (square), metres")


def field_config(args: argparse.Namespace) -> FieldConfig:
    return FieldConfig(pallets=args.pallets, cubic=args.cubic, max_units=args.max_units, post_width_m=args.post_width_m)


def cmd_generate(args: argparse.Namespace) -> int:
    from planlearn.terrain.stepfield import generate, write_csv

    field = generate(args.pattern, args.seed, field_config(args))
    write_csv(field, args.out)
    print(f"{args.out}: {field.rows} × {field.cols} posts, {field.length_m:.2f} m × {field.width_m:.2f} m, "
          f"heights {field.heights_m.min():.2f}–{field.heights_m.max():.2f} m")  # fmt: skip
    return 0


def cmd_calibrate(args: argparse.Namespace) -> int:
    from planlearn.terrain.calibration import Job, calibrate, summarize

    config = field_config(args)
    jobs = [Job(args.seed + i, args.pattern[0], config, search_budget=args.budget) for i in range(args.count)]
    print(summarize(calibrate(jobs, args.workers)))
    return 0


def cmd_export_scene(args: argparse.Namespace) -> int:
    from planlearn.terrain.scene import export_scene
    from planlearn.terrain.stepfield import read_csv

    path = export_scene(read_csv(args.field, args.post_width_m), args.out)
    print(f"{path}: open with `python -m mujoco.viewer --mjcf {path}`")
    return 0


def add_source_options(p: argparse.ArgumentParser) -> None:
    """Fields from CSV files (``--fields``) or generated on the fly (``--count N --seed S`` + field options)."""
    p.add_argument("--fields", nargs="+", metavar="CSV", help="step-field CSVs")
    p.add_argument("--count", type=int, help="generate this many fields instead, seeds SEED … SEED+COUNT-1")
    p.add_argument("--seed", type=int, default=0, help="first seed of generated fields")
    add_field_options(p)


def sources(args: argparse.Namespace) -> list[FieldSource]:
    from planlearn.terrain.dataset import sources_from_files, sources_from_seeds

    if bool(args.fields) == (args.count is not None):
        raise SystemExit("give either --fields F1.csv ... or --count N [--seed S]")
    if args.fields:
        return sources_from_files(args.fields, args.post_width_m)
    return sources_from_seeds(args.count, args.seed, args.pattern[0], field_config(args))


def add_instructor_options(p: argparse.ArgumentParser) -> None:
    from planlearn.terrain.instructor import InstructorConfig

    p.add_argument("--budget", type=int, default=InstructorConfig.budget, help="A* node expansions per field")
    p.add_argument("--weight", type=float, default=InstructorConfig.weight, help="heuristic weight (1: plain A*)")
    p.add_argument("--workers", type=int, default=2, help="parallel processes (fields run in parallel)")


def instructor_config(args: argparse.Namespace) -> InstructorConfig:
    from planlearn.terrain.instructor import InstructorConfig

    return InstructorConfig(budget=args.budget, weight=args.weight)


def cmd_instruct(args: argparse.Namespace) -> int:
    from planlearn.terrain.dataset import instruct, log_path

    todo = sources(args)
    try:
        s = instruct(todo, args.out, instructor_config(args), workers=args.workers, progress=not args.quiet,
                     max_fields=args.max_fields)  # fmt: skip
    except KeyboardInterrupt:
        print(f"\ninterrupted: finished fields are in {args.out}; run the same command again to resume")
        return 130
    print(f"{args.out}: {s.ran} fields searched ({s.skipped} of {s.fields} already done), paths found on {s.found}, "
          f"{s.examples} examples written; per-field log {log_path(args.out)}")  # fmt: skip
    if s.not_exact:
        print(f"warning: the replay differed from the search on {', '.join(s.not_exact)}")
        return 1
    return 0


def cmd_train(args: argparse.Namespace) -> int:
    from planlearn.terrain.examples import read_examples
    from planlearn.terrain.learning import cross_validate, learner_from_args, train_summary
    from planlearn.terrain.tree import format_rules, save_model

    data = read_examples(args.data)
    learner = learner_from_args(args).fit(data.X, data.y, data.feature_names)
    model = learner.model_
    save_model(model, args.out)
    if not args.quiet:
        print(format_rules(model))
        print()
    cv = cross_validate(data, lambda: learner_from_args(args), folds=args.cv) if args.cv > 1 else None
    print(train_summary(model, data, cv))
    print(f"model written to {args.out}")
    return 0


def cmd_dagger(args: argparse.Namespace) -> int:
    from planlearn.terrain.dagger import DaggerConfig, dagger
    from planlearn.terrain.dataset import sources_from_seeds
    from planlearn.terrain.instructor import InstructorConfig
    from planlearn.terrain.learning import learner_params
    from planlearn.terrain.tree import format_rules, save_model

    config = DaggerConfig(rounds=args.rounds, states_per_run=args.states, path_labels=args.labels,
                          query=InstructorConfig(budget=args.budget, weight=args.weight),
                          seed=args.state_seed)  # fmt: skip
    fields = field_config(args)
    rounds = [sources_from_seeds(args.count, args.seed + r * args.count, args.pattern[0], fields)
              for r in range(args.rounds)]  # fmt: skip
    learner, params = learner_params(args)
    try:
        model, history = dagger(args.data, args.dagger_out, rounds, learner, params, config, workers=args.workers,
                                progress=not args.quiet)  # fmt: skip
    except KeyboardInterrupt:
        print(f"\ninterrupted: labelled fields are in {args.dagger_out}; run the same command again to resume")
        return 130
    save_model(model, args.out)
    if not args.quiet:
        print(format_rules(model))
    for h in history:
        print(f"round {h.round}: the tree of {h.model_leaves} leaves drove {args.count} fields; "
              f"{h.added} labelled examples added, {h.examples} in all")  # fmt: skip
    print(f"final tree: {model.n_leaves} leaves, depth {model.depth}; written to {args.out}")
    return 0


def cmd_evaluate(args: argparse.Namespace) -> int:
    from planlearn.io import atomic_write_json
    from planlearn.terrain.evaluate import evaluate, format_table
    from planlearn.terrain.tree import load_model
    from planlearn.viz.commands import film_evaluation

    model = load_model(args.model) if args.model else None
    controllers = args.controllers if model is not None else [c for c in args.controllers if c != "tree"]
    todo = sources(args)
    result = evaluate(todo, model, controllers, instructor_config(args), workers=args.workers,
                      seed=args.random_seed, progress=not args.quiet)  # fmt: skip
    result["model"] = args.model
    print(format_table(result["summary"]))
    if args.json:
        atomic_write_json(args.json, result)
        print(f"per-field results in {args.json}")
        if not args.no_plots:
            from planlearn.viz.terrain_plots import write_evaluation_plots
            from planlearn.viz.tree_plots import write_tree_plot

            # the paths recorded in the JSON are drawn as they are: nothing is re-run for the figures
            figures = write_evaluation_plots(args.json, result, max_fields=args.plot_fields or len(todo))
            if model is not None and "tree" in controllers:
                figures.append(write_tree_plot(args.json, model))  # results.json → results.tree.png
            print("figures: " + ", ".join(str(f) for f in figures))
    film_evaluation(args, todo, model)  # last: without GL the results and figures are written before the error
    return 0


def add_terrain_parser(sub: argparse._SubParsersAction) -> argparse._SubParsersAction:
    """Add the ``terrain`` commands to the top-level sub-parsers; returns terrain's own."""
    terrain = sub.add_parser("terrain", help="rover on step fields (paper §2)").add_subparsers(
        dest="terrain", required=True
    )
    p = terrain.add_parser("generate", help="write a seeded NIST-style step field as CSV (heights in metres)")
    add_field_options(p)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", required=True, help="CSV file to write")
    p.set_defaults(handler=cmd_generate)

    p = terrain.add_parser("calibrate", help="always-forward failure rate (and a search's) on seeded fields")
    add_field_options(p)
    p.add_argument("--count", type=int, default=30, help="fields, seeds SEED … SEED+COUNT-1")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--budget", type=int, default=0, help="search expansions per field (0: forward only)")
    p.add_argument("--workers", type=int, default=2)
    p.set_defaults(handler=cmd_calibrate)

    p = terrain.add_parser("export-scene", help="write scene.xml + rover.xml of a field for MuJoCo's viewer")
    p.add_argument("field", help="step-field CSV")
    p.add_argument("--post-width-m", type=float, default=DEFAULT_POST_WIDTH_M)
    p.add_argument("--out", required=True, help="directory to write")
    p.set_defaults(handler=cmd_export_scene)

    p = terrain.add_parser("instruct", help="A* instructor on fields, replayed into an examples CSV (resumable)")
    add_source_options(p)
    add_instructor_options(p)
    p.add_argument("--out", required=True, help="examples CSV (appended to; rerun to resume)")
    p.add_argument("--max-fields", type=int, default=None, help="stop after this many new fields")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(handler=cmd_instruct)

    from planlearn.terrain.learning import add_learner_options

    p = terrain.add_parser("train", help="learn a decision tree from examples; print its rules; save it as JSON")
    p.add_argument("--data", required=True, help="examples CSV from `terrain instruct`")
    p.add_argument("--out", required=True, help="model JSON to write")
    add_learner_options(p)
    p.add_argument("--cv", type=int, default=5, help="folds of field-grouped cross-validation (0: none)")
    p.add_argument("--quiet", action="store_true", help="do not print the rules")
    p.set_defaults(handler=cmd_train)

    p = terrain.add_parser("dagger", help="DAgger rounds: the tree drives, the instructor labels its states")
    p.add_argument("--data", required=True, help="examples CSV from `terrain instruct` (the first round's data)")
    p.add_argument("--dagger-out", required=True, help="CSV collecting the labelled examples (resumable)")
    p.add_argument("--out", required=True, help="model JSON trained on everything")
    p.add_argument("--rounds", type=int, default=2)
    p.add_argument("--count", type=int, default=60, help="fresh fields per round")
    p.add_argument("--seed", type=int, default=20000, help="first seed; round r uses SEED + r·COUNT onwards")
    add_field_options(p)
    p.add_argument("--states", type=int, default=6, help="states of each run the instructor labels")
    p.add_argument("--labels", type=int, default=3, help="actions of the instructor's path recorded per state")
    p.add_argument("--state-seed", type=int, default=0, help="seeds the choice of the states labelled at random")
    p.add_argument("--budget", type=int, default=150, help="A* expansions per labelling search")
    p.add_argument("--weight", type=float, default=2.0, help="heuristic weight of the labelling searches")
    p.add_argument("--workers", type=int, default=2)
    add_learner_options(p)
    p.add_argument("--quiet", action="store_true")
    p.set_defaults(handler=cmd_dagger)

    from planlearn.terrain.evaluate import CONTROLLERS

    p = terrain.add_parser("evaluate", help="drive the tree closed loop beside the instructor, forward and random")
    p.add_argument("--model", help="model JSON from `terrain train` (without it the tree is left out)")
    add_source_options(p)
    add_instructor_options(p)
    p.add_argument("--controllers", nargs="+", default=list(CONTROLLERS), choices=list(CONTROLLERS))
    p.add_argument("--random-seed", type=int, default=0, help="seed of the random controller")
    p.add_argument("--json", help="write per-field results (each run's path and actions too) here")
    p.add_argument("--no-plots", action="store_true", help="no figures beside --json (summary, height maps, tree)")
    p.add_argument("--plot-fields", type=int, default=0, metavar="N", help="height maps of the first N fields only")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    from planlearn.viz.commands import add_video_option

    add_video_option(p)  # --video run.mp4: each controller on the first field, as run.<controller>.mp4
    p.set_defaults(handler=cmd_evaluate)
    return terrain
