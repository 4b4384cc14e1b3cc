"""``planlearn plot …``, ``planlearn report`` and ``planlearn check-gl``: figures, the HTML report, the GL check."""

from __future__ import annotations

import argparse
from pathlib import Path

from planlearn.cli.argtypes import field_limit, output_file, seed, tree_depth
from planlearn.cli.options import MODEL_HELP, load_tree, named_controllers
from planlearn.errors import OptionError
from planlearn.io import read_json
from planlearn.sim.render import check_gl
from planlearn.terrain.control.controllers import CONTROLLERS, ControllerSettings
from planlearn.terrain.world.stepfield import read_csv
from planlearn.viz.html import REPORT_NAME
from planlearn.viz.region_plot import DEFAULT_OUT

# matplotlib and the figure modules load in the handlers that draw, so `planlearn --help` stays quick.


def cmd_plot_gait(args: argparse.Namespace) -> int:
    from planlearn.viz.gait_plots import write_experiment_plots

    for p in write_experiment_plots(args.json, read_json(args.json, allow_nan=True)):
        print(p)
    return 0


def cmd_plot_evaluation(args: argparse.Namespace) -> int:
    from planlearn.terrain.control.evaluation import Evaluation
    from planlearn.viz.terrain_plots import plot_evaluation

    if args.trace:
        raise OptionError("--trace is gone: every evaluation file records its paths (leave the option out)")
    for p in plot_evaluation(Evaluation.load(args.json), args.json, args.max_fields):
        print(p)
    return 0


def cmd_plot_tree(args: argparse.Namespace) -> int:
    from planlearn.viz.tree_plots import plot_tree

    depth = args.max_depth or None
    out = args.out or Path(args.model).with_suffix("").with_suffix(".tree.png")
    print(plot_tree(args.model, out, depth))
    return 0


def cmd_plot_field(args: argparse.Namespace) -> int:
    from planlearn.viz.terrain_plots import plot_height_map, trace_paths

    field = read_csv(args.field)
    settings = ControllerSettings(model=load_tree(args.model))
    traced = trace_paths(field, named_controllers(args.controllers, settings), field_id=args.field)
    out = args.out or str(Path(args.field).with_suffix(".map.png"))
    print(plot_height_map(field, out, traced.paths, outcomes=traced.outcomes, title=f"{args.field}: paths"))
    return 0


def cmd_plot_regions(args: argparse.Namespace) -> int:
    from planlearn.viz.region_plot import plot_region_layout

    print(plot_region_layout(args.out, args.seed))
    return 0


def cmd_report(args: argparse.Namespace) -> int:
    from planlearn.viz.report import write_report

    path = write_report(args.run_dir, args.out, title=args.title, max_fields=args.max_fields)
    print(f"report: {path} ({path.stat().st_size / 1e3:.0f} kB, self-contained)")
    return 0


def cmd_check_gl(args: argparse.Namespace) -> int:
    print(check_gl())
    return 0


def add_viz_parsers(sub: argparse._SubParsersAction) -> None:
    """``plot gait|evaluation|tree|field|regions``, ``report`` and ``check-gl``."""
    plot = sub.add_parser("plot", help="figures (PNG) from results").add_subparsers(dest="plot", required=True)
    p = plot.add_parser("gait", help="learning curves and trials histogram beside an experiment JSON")
    p.add_argument("json", help="`gait experiment --json` file")
    p.set_defaults(handler=cmd_plot_gait)

    p = plot.add_parser("evaluation", help="summary and height maps with paths beside an evaluate JSON")
    p.add_argument("json", help="`terrain evaluate --json` file")
    p.add_argument("--max-fields", type=field_limit, default=4, help="height maps for at most this many fields")
    p.add_argument("--trace", action="store_true", help=argparse.SUPPRESS)  # gone: files record their paths
    p.set_defaults(handler=cmd_plot_evaluation)

    p = plot.add_parser("tree", help="the learned tree as a figure (model.json → model.tree.png)")
    p.add_argument("model", help="`terrain train --out` model JSON")
    p.add_argument("--out", default=None, type=output_file, help="PNG to write")
    p.add_argument(
        "--max-depth", type=tree_depth, default=5, help="draw deeper subtrees as their majority leaf (0: all)"
    )
    p.set_defaults(handler=cmd_plot_tree)

    p = plot.add_parser("field", help="a field's height map with the controllers' paths (runs them)")
    p.add_argument("field", help="step-field CSV")
    p.add_argument(
        "--controllers",
        nargs="+",
        default=["instructor", "tree"],
        choices=list(CONTROLLERS),
        help="the controllers driven on the field (the tree only with --model)",
    )
    p.add_argument("--model", default=None, help=MODEL_HELP)
    p.add_argument("--out", default=None, type=output_file, help="PNG to write (default FIELD.map.png)")
    p.set_defaults(handler=cmd_plot_field)

    p = plot.add_parser("regions", help="the feature regions over one range image (Figure 2)")
    p.add_argument("--out", default=str(DEFAULT_OUT), type=output_file, help=f"PNG to write (default {DEFAULT_OUT})")
    p.add_argument("--seed", type=seed, default=3, help="random field seen in the range image")
    p.set_defaults(handler=cmd_plot_regions)

    p = sub.add_parser("report", help="one self-contained HTML page of a run directory's tables and figures")
    p.add_argument("run_dir", metavar="RUN_DIR", help="directory a run wrote its results to")
    p.add_argument("--out", default=None, type=output_file, help=f"HTML file to write (default RUN_DIR/{REPORT_NAME})")
    p.add_argument("--title", default=None, help="page title")
    p.add_argument("--max-fields", type=field_limit, default=4, help="height maps with paths per evaluation")
    p.set_defaults(handler=cmd_report)

    p = sub.add_parser("check-gl", help="which headless GL back-ends render here (each in a fresh process)")
    p.set_defaults(handler=cmd_check_gl)
