"""The envisaging rover's map as a film inset: orientation, unseen cells, the rover's dot, and the legend under it
(what the colours mean, where forward is); no GL needed."""

from __future__ import annotations

import numpy as np

from planlearn.terrain.world.mapping import Footprint, TerrainMap
from planlearn.viz.map_inset import ROVER_RGB, UNSEEN_RGB, legend_image, map_image, map_panel, paste_top_right


def _map() -> TerrainMap:
    fp = Footprint(rows=4, cols=6, post_width_m=0.1)
    m = TerrainMap(fp)
    # a dense cloud of returns on the first row's rightmost post (x 0–0.1 m, y −0.3 to −0.2 m), 20 cm high
    xs, ys = np.meshgrid(np.linspace(0.03, 0.07, 5), np.linspace(-0.27, -0.23, 5))
    m.integrate(np.column_stack([xs.ravel(), ys.ravel(), np.full(xs.size, 0.2)]))
    return m


def test_the_map_is_drawn_from_above_with_forward_up_and_left_on_the_left() -> None:
    image = map_image(_map(), None, height_px=40)
    assert image.shape == (40, 60, 3) and image.dtype == np.uint8  # 10 px per post
    seen = image[35, 55]  # row 0 at the bottom, the rightmost column (−y) on the right
    assert tuple(seen) != UNSEEN_RGB
    assert tuple(image[5, 5]) == UNSEEN_RGB, "never-seen posts stay grey"


def test_the_rover_is_a_red_dot_where_it_is() -> None:
    image = map_image(_map(), (0.35, 0.25), height_px=40)  # far row, leftmost column
    assert tuple(image[int((4 - 3.5) * 10), int((0.3 - 0.25) / 0.1 * 10)]) == ROVER_RGB


def test_the_inset_is_pasted_top_right_and_cropped_to_a_small_frame() -> None:
    frame = np.zeros((120, 160, 3), np.uint8)
    out = paste_top_right(frame, np.full((40, 60, 3), 7, np.uint8))
    assert (out[10:50, 90:150] == 7).all() and out[9, 100, 0] == 255 and frame.max() == 0
    tiny = paste_top_right(np.zeros((30, 30, 3), np.uint8), np.full((40, 60, 3), 7, np.uint8))
    assert tiny.shape == (30, 30, 3)


def test_the_panel_puts_a_legend_under_the_map_never_over_it() -> None:
    image = map_image(_map(), (0.35, 0.25), height_px=160)  # 40 px a post: 240 × 160
    panel = map_panel(_map(), (0.35, 0.25), height_px=160)
    left = (panel.shape[1] - image.shape[1]) // 2
    assert panel.shape[0] > image.shape[0] and panel.shape[1] >= image.shape[1]
    assert (panel[: image.shape[0], left : left + image.shape[1]] == image).all(), "the map is drawn as it is"
    legend = panel[image.shape[0] :].reshape(-1, 3)
    colours = {tuple(int(v) for v in p) for p in legend}
    assert UNSEEN_RGB in colours and ROVER_RGB in colours, "the legend shows unseen posts and the rover"
    bar = [c for c in colours if c[2] > 100 and c[0] < 80]  # viridis' blues and purples: the height scale
    assert len(bar) >= 5
    assert (0, 0, 0) in colours, "its text and the forward arrow"


def test_the_legend_says_what_the_map_shows_and_which_way_is_forward() -> None:
    legend = legend_image(12)
    assert not legend.flags.writeable, "drawn once, shared by every frame"
    assert legend.shape[0] >= 4 * 12, "four lines: heights, unseen, rover, forward"
    black = (legend == 0).all(axis=2)[:, : 3 * 12 + 3]  # the key column: the arrow is the only black in it
    ys, xs = np.nonzero(black)
    tip, foot = ys.min(), ys.max()
    assert foot - tip >= 8 and tip > 3 * legend.shape[0] // 4 - 4, "an arrow on the last line"
    assert np.ptp(xs[ys == tip]) <= 2 < np.ptp(xs[ys == tip + 4]), "pointed up the page: forward is up the map"
    assert np.ptp(xs[ys == foot]) <= 2, "on a shaft"


def test_a_frame_too_small_for_the_legend_shows_the_map_alone() -> None:
    image = map_image(_map(), None, height_px=40)
    assert (map_panel(_map(), None, height_px=40, max_width_px=64) == image).all()
    assert map_panel(_map(), None, height_px=40).shape[0] > image.shape[0]
