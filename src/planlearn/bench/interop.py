"""How well a step field is rebuilt from a simulated range scan of it (``--only interop-scan``)."""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

from planlearn.interop.pointcloud import PostGrid, ReconstructConfig, compare, reconstruct
from planlearn.interop.scan import FULL_RESOLUTION, ScanPose, ring_poses, scan_field
from planlearn.terrain.world.stepfield import FieldConfig, generate


def reconstruction_report(seeds: Sequence[int] = (0, 1, 2, 3), noise_sd_m: float = 0.01, max_units: int = 6) -> str:
    """Markdown: fields generated, scanned from 12 ring poses (and from 4, and 1 before the field), rebuilt with
    the default and with a 90th-percentile estimator, compared with the generated heights."""
    config = FieldConfig(max_units=max_units)
    imager = dataclasses.replace(FULL_RESOLUTION, noise_sd_m=noise_sd_m)
    estimators = {
        "median, central 60 % (default)": ReconstructConfig(unit_m=config.unit_m),
        "90th percentile, central 80 %": ReconstructConfig(90.0, 0.8, unit_m=config.unit_m),
    }
    lines = [
        "| poses | estimator | seen | seen within ½ unit | all within ½ unit (filled) | RMS (seen, unquantised) |",
        "|---|---|---|---|---|---|",
    ]
    for label, per_side in (("12 around", 3), ("4 around", 1), ("1 before row 0", 0)):
        clouds = []
        for seed in seeds:
            field = generate("random", seed, config)
            poses = ring_poses(field, per_side) if per_side else [ScanPose(-0.45, 0.0, 0.0)]
            clouds.append((field, scan_field(field, poses, imager, seed=seed)))
        for name, est in estimators.items():
            errs = [compare(reconstruct(c, PostGrid.of(f), est), f, config.unit_m) for f, c in clouds]
            raw = [compare(reconstruct(c, PostGrid.of(f), dataclasses.replace(est, unit_m=None)), f, config.unit_m)
                   for f, c in clouds]  # fmt: skip

            def span(values: list[float]) -> str:
                lo, hi = 100 * min(values), 100 * max(values)
                return f"{lo:.1f} %" if abs(hi - lo) < 0.05 else f"{lo:.1f}–{hi:.1f} %"

            lines.append(
                f"| {label} | {name} | {span([e.seen_fraction for e in errs])} |"
                f" {span([e.seen_within_half_unit for e in errs])} | {span([e.all_within_half_unit for e in errs])} |"
                f" {1000 * max(e.seen_rms_m for e in raw):.1f} mm (worst field) |"
            )
    return (
        "## Interop: step fields reconstructed from simulated range scans\n\n"
        "Command: `.venv/bin/python -m planlearn.bench --only interop-scan`\n\n"
        f""
        f"Random fields, seeds {', '.join(map(str, seeds))}: 12 × 12 posts of 0.1 m, height unit 0.05 m, up to "
        f"{max_units} units; the rover's range imager at 176 × 144 pixels with {1000 * noise_sd_m:.0f} mm range noise; "
        "heights quantised to the unit (RMS before quantising). Ranges over the fields.\n\n" + "\n".join(lines) + "\n"
    )
