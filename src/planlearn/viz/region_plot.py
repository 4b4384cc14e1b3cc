"""Figure 2 of the paper for this rover: the feature regions over a sample range image's points.

``planlearn plot regions [--out docs/figures/regions.png] [--seed 3]`` draws the regions of
``planlearn.terrain.learning.features.REGIONS`` (heading frame, seen from above, forward up the page) over the
points of one range-image frame taken at the start of a field, coloured by height, with the rover's outline.
"""

from __future__ import annotations

from pathlib import Path

from planlearn.terrain.learning.features import FeatureConfig, FeatureExtractor
from planlearn.terrain.world.rover import Rover
from planlearn.terrain.world.stepfield import generate
from planlearn.viz.style import legend_below, save_figure

DEFAULT_OUT = Path("docs") / "figures" / "regions.png"


def plot_region_layout(out: str | Path = DEFAULT_OUT, seed: int = 3, config: FeatureConfig | None = None) -> Path:
    import matplotlib.pyplot as plt
    from matplotlib.patches import Rectangle

    config = config or FeatureConfig()
    rover = Rover(generate("rubble", seed))  # the field docs/figures/regions.png was drawn on
    rover.apply("forward")  # one action in: the view then holds some of the field
    extractor = FeatureExtractor(config)
    pts = extractor.points(rover.range_image(), rover.attitude())
    fig, ax = plt.subplots(figsize=(7.5, 8.3), dpi=110, layout="constrained")
    # Robot frame x forward → up the page, y left → left on the page: plot (-y, x).
    sc = ax.scatter(-pts[:, 1], pts[:, 0], c=pts[:, 2], s=6, cmap="viridis", vmin=-0.05, vmax=0.25)
    fig.colorbar(sc, ax=ax, shrink=0.7, label="height above the wheel plane (m)")
    colours = plt.get_cmap("tab10")
    for i, r in enumerate(config.regions):
        whole = r.area_m2 > 0.5  # the wide regions: dashed, named in the legend (their outlines overlap others')
        ec = colours(i % 10)
        ax.add_patch(Rectangle((-r.y_m[1], r.x_m[0]), r.y_m[1] - r.y_m[0], r.x_m[1] - r.x_m[0], fill=False,
                               lw=1.2 if whole else 2.0, ls="--" if whole else "-", ec=ec,
                               label=f"{r.name} (dashed)" if whole else None))  # fmt: skip
        if not whole:
            ax.text(-(r.y_m[0] + r.y_m[1]) / 2, (r.x_m[0] + r.x_m[1]) / 2, r.name, ha="center", va="center",
                    fontsize=8, color=ec, bbox={"fc": "white", "ec": "none", "alpha": 0.8, "pad": 1})  # fmt: skip
    # The rover from models/rover.xml: chassis 0.38 × 0.30 m, wheels 0.2 m × 0.08 m at x ±0.16, y ±0.20.
    ax.add_patch(Rectangle((-0.15, -0.19), 0.30, 0.38, fc="0.7", ec="k"))
    for wx in (-0.16, 0.16):
        for wy in (-0.20, 0.20):
            ax.add_patch(Rectangle((-wy - 0.04, wx - 0.10), 0.08, 0.20, fc="0.2", ec="k"))
    ax.annotate("", xy=(0, 0.27), xytext=(0, 0.0), arrowprops={"arrowstyle": "->", "lw": 1.5})
    ax.set_xlim(-0.75, 0.75)
    ax.set_ylim(-0.3, 1.4)
    ax.set_aspect("equal")
    ax.xaxis.set_major_formatter(lambda v, _: f"{-v:+.1f}" if v else "0")  # the ticks read y, left positive
    ax.set_xlabel("y (m, heading frame): left +, right −")
    ax.set_ylabel("x forward (m)")
    ax.set_title(f"Feature regions over one range image\n(rubble field seed {seed}, after one forward action)",
                 fontsize=10)  # fmt: skip
    ax.grid(alpha=0.3)
    legend_below(fig, ncols=4, title="wide regions (the others are named in place)", title_fontsize=8)
    return save_figure(fig, out)
