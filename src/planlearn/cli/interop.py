"""``planlearn terrain import-png|export-png|import-ply|scan-ply|export-arff``: fields and examples to and from the
formats other tools use (docs/interop.md). Handlers return an exit code; user-file problems raise ``InputError``.
"""

from __future__ import annotations

import argparse
import dataclasses
import math

from planlearn.cli.argtypes import degrees, field_cols, field_rows, metres, output_file, post_width_m
from planlearn.cli.config_options import ConfigOptions, add_config_options, config_from_args, declared
from planlearn.errors import InputError, OptionError, SourceLocation
from planlearn.interop.arff import write_arff
from planlearn.interop.heightmap import HeightMapConfig, read_heightmap, write_heightmap
from planlearn.interop.ply import read_ply, write_ply
from planlearn.interop.pointcloud import (
    PostGrid,
    ReconstructConfig,
    ReconstructionError,
    compare,
    reconstruct,
)
from planlearn.interop.scan import ScanConfig, scan
from planlearn.terrain.world.stepfield import CUBIC_UNITS, DEFAULT_POST_WIDTH_M, StepField, read_csv, write_csv

# Every field of HeightMapConfig and ReconstructConfig is an option (planlearn.cli.config_options); a command adds
# them in parts (``_only``) where argparse groups some: one of a height scale or a maximum height, one of --unit-m or
# --cubic (the NIST height unit, a multiple of the post width: not a field).
HEIGHTMAP_OPTIONS = ConfigOptions(HeightMapConfig, types={"post_width_m": post_width_m})
RECONSTRUCT_OPTIONS = ConfigOptions(ReconstructConfig)
_SCALE = ("height_scale_m", "max_height_m")
# HeightMapConfig() refuses (it needs a height scale or a maximum height): its declared defaults, shown in --help
_HEIGHTMAP_DEFAULTS = declared(HeightMapConfig)
# export-png writes a PNG at a height scale: its default, 1 mm per grey level
EXPORT_DEFAULTS = HeightMapConfig(height_scale_m=0.001)
EXPORT_FIELDS = ("post_width_m", "height_scale_m", "pixels_per_post", "orientation")


def _only(options: ConfigOptions, *names: str) -> ConfigOptions:
    """The options of ``names`` alone (``_without``: all but them)."""
    return dataclasses.replace(options, omit=frozenset(f.name for f in dataclasses.fields(options.config)) - {*names})


def _without(options: ConfigOptions, *names: str) -> ConfigOptions:
    return dataclasses.replace(options, omit=frozenset(names))


def _add_unit_options(p: argparse.ArgumentParser, options: ConfigOptions, defaults: object = None) -> None:
    g = p.add_mutually_exclusive_group()
    add_config_options(g, _only(options, "unit_m"), defaults)
    g.add_argument(
        "--cubic", choices=sorted(CUBIC_UNITS), default=None,
        help="snap heights to the NIST height unit: the post width × 1 (full) or × ½ (half)",
    )  # fmt: skip


def _unit(args: argparse.Namespace) -> float | None:
    if args.cubic is not None:
        return CUBIC_UNITS[args.cubic] * args.post_width_m
    return args.unit_m


def _describe(field: StepField) -> str:
    return (
        f"{field.rows} × {field.cols} posts of {field.post_width_m:g} m, heights "
        f"{field.heights_m.min():.3f}–{field.heights_m.max():.3f} m"
    )


# ---- terrain import-png -------------------------------------------------------------------------------------
def add_import_png_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("image", help="greyscale height map (PNG, 8 or 16 bits per pixel)")
    p.add_argument("--out", required=True, type=output_file, help="step-field CSV to write")
    add_config_options(p.add_mutually_exclusive_group(required=True), _only(HEIGHTMAP_OPTIONS, *_SCALE),
                       _HEIGHTMAP_DEFAULTS)  # fmt: skip
    add_config_options(p, _without(HEIGHTMAP_OPTIONS, *_SCALE, "unit_m"), _HEIGHTMAP_DEFAULTS)
    _add_unit_options(p, HEIGHTMAP_OPTIONS, _HEIGHTMAP_DEFAULTS)


def import_png_config(args: argparse.Namespace) -> HeightMapConfig:
    """The height map's configuration (every field from its option; ``--cubic`` sets the height unit)."""
    # every field is replaced: the height scale of the base is only there for it to be a HeightMapConfig
    config: HeightMapConfig = config_from_args(args, HEIGHTMAP_OPTIONS, EXPORT_DEFAULTS)
    return config if args.cubic is None else dataclasses.replace(config, unit_m=_unit(args))


def cmd_import_png(args: argparse.Namespace) -> int:
    config = import_png_config(args)
    field = read_heightmap(args.image, config)
    write_csv(field, args.out)
    print(f"{args.out}: {_describe(field)}")
    return 0


# ---- terrain export-png -------------------------------------------------------------------------------------
def add_export_png_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("field", help="step-field CSV")
    p.add_argument("--out", required=True, type=output_file, help="PNG to write (16-bit greyscale)")
    add_config_options(p, _only(HEIGHTMAP_OPTIONS, *EXPORT_FIELDS), EXPORT_DEFAULTS)


def cmd_export_png(args: argparse.Namespace) -> int:
    config: HeightMapConfig = config_from_args(args, _only(HEIGHTMAP_OPTIONS, *EXPORT_FIELDS), EXPORT_DEFAULTS)
    field = read_csv(args.field, config.post_width_m)
    scale = config.height_scale_m
    assert scale is not None  # EXPORT_DEFAULTS has one, and its option refuses none
    try:
        write_heightmap(field, args.out, scale, config.orientation, 16, config.pixels_per_post)
    except ValueError as exc:
        raise OptionError(str(exc)) from None
    back = f"planlearn terrain import-png {args.out} --height-scale-m {scale:g} --out FIELD.csv"
    print(f"{args.out}: 16-bit height map, {scale:g} m per grey level; read it back with `{back}`")
    return 0


# ---- terrain import-ply -------------------------------------------------------------------------------------
def add_import_ply_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("cloud", help="point cloud (PLY, ASCII or binary), e.g. a range scan of the field")
    p.add_argument("--out", required=True, type=output_file, help="step-field CSV to write")
    p.add_argument("--rows", type=field_rows, required=True, help="rows of posts (along the direction of travel)")
    p.add_argument("--cols", type=field_cols, required=True, help="columns of posts (across)")
    p.add_argument("--post-width-m", type=post_width_m, default=DEFAULT_POST_WIDTH_M, help="post size (square), metres")
    p.add_argument(
        "--origin", type=metres, nargs=3, default=(0.0, 0.0, 0.0), metavar=("X", "Y", "Z"),
        help="the field's origin in the cloud's frame: row 0's leading edge, on the centre line, at floor level",
    )  # fmt: skip
    p.add_argument("--yaw-deg", type=degrees, default=0.0, help="heading of the field's rows (+x) in the cloud's frame")
    add_config_options(p, _without(RECONSTRUCT_OPTIONS, "unit_m"))
    p.add_argument("--truth", default=None, metavar="CSV", help="a field to compare the reconstruction with")
    _add_unit_options(p, RECONSTRUCT_OPTIONS)


def reconstruct_config(args: argparse.Namespace) -> ReconstructConfig:
    """The reconstruction's configuration (every field from its option; ``--cubic`` sets the height unit)."""
    config: ReconstructConfig = config_from_args(args, RECONSTRUCT_OPTIONS)
    return config if args.cubic is None else dataclasses.replace(config, unit_m=_unit(args))


def cmd_import_ply(args: argparse.Namespace) -> int:
    try:
        grid = PostGrid(args.rows, args.cols, args.post_width_m, tuple(args.origin), math.radians(args.yaw_deg))
    except ValueError as exc:
        raise OptionError(str(exc)) from None
    config = reconstruct_config(args)
    cloud = read_ply(args.cloud)
    try:
        result = reconstruct(cloud, grid, config)
    except ReconstructionError as exc:
        raise InputError(SourceLocation(args.cloud), str(exc)) from None
    write_csv(result.field, args.out)
    unseen = int((~result.seen).sum())
    print(f"{args.out}: {_describe(result.field)} from {len(cloud)} points; {unseen} of {result.seen.size} posts "
          f"unseen" + (f" (filled: {args.fill})" if unseen else ""))  # fmt: skip
    if args.truth:
        truth = read_csv(args.truth, args.post_width_m)
        if truth.heights_m.shape != result.field.heights_m.shape:
            raise InputError(SourceLocation(args.truth), f"is {truth.rows} × {truth.cols} posts, not {args.rows} × "
                             f"{args.cols}")  # fmt: skip
        unit = _unit(args) or CUBIC_UNITS["half"] * args.post_width_m
        print(f"\ncompared with {args.truth} (height unit {unit:g} m):\n")
        print(compare(result, truth, unit).markdown())
    return 0


# ---- terrain scan-ply ---------------------------------------------------------------------------------------
SCAN_OPTIONS = ConfigOptions(ScanConfig)


def add_scan_ply_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("field", help="step-field CSV to scan")
    p.add_argument("--out", required=True, type=output_file, help="PLY to write (world frame: the field's own)")
    p.add_argument(
        "--post-width-m", type=post_width_m, default=DEFAULT_POST_WIDTH_M, help="the CSV's post size, metres"
    )
    add_config_options(p, SCAN_OPTIONS)
    p.add_argument("--ascii", action="store_true", help="ASCII PLY instead of binary little-endian")


def cmd_scan_ply(args: argparse.Namespace) -> int:
    field = read_csv(args.field, args.post_width_m)
    config: ScanConfig = config_from_args(args, SCAN_OPTIONS)
    points = scan(field, config)
    poses = 4 * config.per_side
    comments = [f"planlearn simulated range scan of {args.field}: {poses} rover poses, noise {config.noise_sd_m} m"]
    write_ply(args.out, points, binary=not args.ascii, comments=comments)
    print(f"{args.out}: {len(points)} points from {poses} poses; reconstruct with `planlearn terrain import-ply "
          f"{args.out} --rows {field.rows} --cols {field.cols} --out FIELD.csv`")  # fmt: skip
    return 0


# ---- terrain export-arff ------------------------------------------------------------------------------------
def add_export_arff_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--data", required=True, help="examples CSV from `terrain instruct`")
    p.add_argument("--out", required=True, type=output_file, help="ARFF file to write")
    p.add_argument("--relation", default=None, help="the @RELATION name (default planlearn-terrain-examples)")
    p.add_argument(
        "--include-ids", action="store_true",
        help="also write the field (STRING) and step columns; remove them in Weka before training",
    )  # fmt: skip


def cmd_export_arff(args: argparse.Namespace) -> int:
    s = write_arff(args.data, args.out, args.relation, args.include_ids)
    print(f"{s.path}: {s.rows} examples, {s.attributes} attributes (class: action), {s.missing} missing values as ?")
    return 0


# ---- wiring -------------------------------------------------------------------------------------------------
def add_terrain_interop_parsers(terrain: argparse._SubParsersAction) -> None:
    """Register the interop commands under ``planlearn terrain``."""
    for name, help_text, add, handler in (
        ("import-png", "a step field from a greyscale height-map PNG", add_import_png_options, cmd_import_png),
        ("export-png", "a step field as a 16-bit height-map PNG", add_export_png_options, cmd_export_png),
        ("import-ply", "a step field reconstructed from a point cloud (PLY)", add_import_ply_options, cmd_import_ply),
        ("scan-ply", "simulated range scan of a field, as a PLY point cloud", add_scan_ply_options, cmd_scan_ply),
        ("export-arff", "training examples as Weka's ARFF", add_export_arff_options, cmd_export_arff),
    ):
        p = terrain.add_parser(name, help=help_text)
        add(p)
        p.set_defaults(handler=handler)
