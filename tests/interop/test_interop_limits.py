"""The interop readers and writers refuse absurd values with one clear error: PNG configs and fields that do not
fit, PLY files with non-finite or duplicate or self-contradicting contents, reconstructions outside the field's
limits, and the command line naming the file for each."""

from __future__ import annotations

import struct
import warnings
import zlib
from pathlib import Path

import numpy as np
import pytest

from planlearn.cli.main import build_parser
from planlearn.errors import InputError
from planlearn.interop.heightmap import HeightMapConfig, heightmap_levels, read_heightmap, write_heightmap
from planlearn.interop.ply import read_ply, write_ply
from planlearn.interop.pointcloud import PostGrid, ReconstructConfig, ReconstructionError, reconstruct
from planlearn.terrain.world.stepfield import FieldConfig, FieldLimits, StepField, generate, write_csv


def _run(*argv: str) -> int:
    args = build_parser().parse_args(list(argv))
    return args.handler(args)


# ---- PNG ----------------------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"height_scale_m": float("inf")}, r"height scale must be a finite number > 0"),
        ({"height_scale_m": float("nan")}, r"height scale must be a finite number > 0"),
        ({"height_scale_m": 0.001, "unit_m": 0.0}, r"height unit must be a finite number > 0"),
        ({"height_scale_m": 0.001, "unit_m": float("inf")}, r"height unit must be a finite number > 0"),
        ({"max_height_m": float("inf")}, r"maximum height must be a finite number above the minimum"),
        ({"max_height_m": float("nan")}, r"maximum height must be a finite number above the minimum"),
        ({"height_scale_m": 0.001, "min_height_m": float("nan")}, r"minimum height must be a finite number ≥ 0"),
        ({"height_scale_m": 0.001, "post_width_m": float("inf")}, r"post width must be a finite number > 0"),
        ({"height_scale_m": 0.001, "pixels_per_post": 1.5}, r"pixels per post must be at least 1"),
    ],
)
def test_height_map_config_refuses_non_finite_values(kwargs: dict[str, object], message: str) -> None:
    with pytest.raises(ValueError, match=message):
        HeightMapConfig(**kwargs)  # type: ignore[arg-type]


def test_export_of_a_field_too_tall_for_16_bits_is_a_clear_error(tmp_path) -> None:
    huge = StepField(np.full((2, 3), 1e308), limits=FieldLimits(max_height_m=1e308))
    with pytest.raises(ValueError, match=r"1e\+308 m, needs grey level inf .* more than the 65535 that 16 bits"):
        write_heightmap(huge, tmp_path / "huge.png")  # was OverflowError (int of inf)
    field = generate("random", 0)
    with pytest.raises(ValueError, match=r"grey level 200000 .* use a height scale of at least 3\.06e-06 m per level"):
        write_heightmap(field, tmp_path / "fine.png", height_scale_m=1e-6)
    write_heightmap(field, tmp_path / "ok.png", height_scale_m=3.06e-6)  # the suggestion works
    for kwargs, message in [
        ({"height_scale_m": 0.0}, "height scale must be a finite number > 0"),
        ({"height_scale_m": float("inf")}, "height scale must be a finite number > 0"),
        ({"bits": 12}, "8 or 16 bits"),
        ({"pixels_per_post": 0}, "pixels per post must be at least 1"),
        ({"pixels_per_post": 10**6}, "more than Pillow reads back"),  # nothing allocated
    ]:
        with pytest.raises(ValueError, match=message):
            write_heightmap(field, tmp_path / "bad.png", **kwargs)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="8 or 16 bits"):
        heightmap_levels(field, 0.001, bits=4)


def test_import_at_a_scale_that_makes_absurd_posts_names_file_and_post(tmp_path) -> None:
    png = tmp_path / "map.png"
    write_heightmap(generate("random", 0), png)  # 1 mm per level: 0 … 200
    with pytest.raises(InputError, match=r"map\.png: the post at row \d+, column \d+ would be [\d.e+]+ m, above the 5"):
        read_heightmap(png, HeightMapConfig(height_scale_m=1.0))
    with pytest.raises(InputError, match=r"check the height scale \(1\.0 m per grey level\)"):
        read_heightmap(png, HeightMapConfig(height_scale_m=1.0))
    with pytest.raises(
        ValueError, match=r"HeightMapConfig\.height_scale_m must be a number > 0 and ≤ 1 or None, got 1e\+300"
    ):
        HeightMapConfig(height_scale_m=1e300)  # a scale past any field: refused before an image is read
    tall = read_heightmap(png, HeightMapConfig(height_scale_m=0.1), FieldLimits(max_height_m=50.0))
    assert tall.heights_m.max() == pytest.approx(20.0)


def _png_declaring(path: Path, width: int, height: int) -> None:
    from PIL import Image

    Image.fromarray(np.zeros((2, 2), dtype=np.uint8)).save(path)
    png = path.read_bytes()
    chunk = b"IHDR" + struct.pack(">II", width, height) + png[24:29]
    path.write_bytes(png[:8] + struct.pack(">I", 13) + chunk + struct.pack(">I", zlib.crc32(chunk)) + png[33:])


def test_an_image_larger_than_the_limits_is_refused_before_decoding(tmp_path) -> None:
    png = tmp_path / "wide.png"
    _png_declaring(png, 1001, 2)
    with pytest.raises(InputError, match=r"wide\.png: the image is 1001 × 2 pixels, more than the 1000 × 1000"):
        read_heightmap(png, HeightMapConfig(height_scale_m=0.001))
    _png_declaring(png, 8001, 8000)  # 64 million pixels, each post of 8 × 8: one post too many, nothing decoded
    with pytest.raises(InputError, match=r"the image is 8001 × 8000 pixels, more than the 8000 × 8000"):
        read_heightmap(png, HeightMapConfig(height_scale_m=0.001, pixels_per_post=8))
    _png_declaring(png, 60000, 60000)  # 3.6 billion pixels: Pillow's decompression-bomb error, as an InputError
    with pytest.raises(InputError, match=r"wide\.png: cannot read the image: DecompressionBombError"):
        read_heightmap(png, HeightMapConfig(height_scale_m=0.001, pixels_per_post=100))
    _png_declaring(png, 900, 900)  # within the limits, but the data holds 2 × 2 pixels
    with pytest.raises(InputError, match=r"wide\.png: cannot read the image"):
        read_heightmap(png, HeightMapConfig(height_scale_m=0.001))
    with pytest.raises(ValueError, match="post width 3 m is outside the limits"):
        read_heightmap(png, HeightMapConfig(height_scale_m=0.001, post_width_m=3.0))


def test_a_corrupt_png_is_an_input_error_whatever_pillow_raises(tmp_path) -> None:
    png = tmp_path / "map.png"
    write_heightmap(generate("random", 0), png)
    data = bytearray(png.read_bytes())
    data[40] ^= 0xFF  # inside the first chunk after IHDR: a checksum error (Pillow raises SyntaxError there)
    png.write_bytes(bytes(data))
    with pytest.raises(InputError, match=r"map\.png: (cannot read the image|not an image)"):
        read_heightmap(png, HeightMapConfig(height_scale_m=0.001))


# ---- PLY ----------------------------------------------------------------------------------------------------
HEAD = "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\nend_header\n"


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (HEAD + "1 2 3\n1 nan 3\n", r"bad\.ply:9: vertex 1 has y = nan: coordinates must be finite"),
        (HEAD + "1 2 inf\n1 2 3\n", r"bad\.ply:8: vertex 0 has z = inf"),
        (HEAD + "1 2 3\n1 2 1e999\n", r"bad\.ply:9: vertex 1 has z = inf"),
        (HEAD + "1 2 3\n1 1_000 3\n", r"bad\.ply:9: '1_000' is not a number \(no '_' between digits\)"),
        (HEAD.replace("property float y\n", "property float y\nproperty uchar y\n"),
         r"bad\.ply:6: the 'vertex' element has two properties named 'y'"),
        ("ply\nformat ascii 1.0\nelement face 1\nproperty list uchar int v\nelement vertex 1\nproperty float x\n"
         "property float y\nproperty float z\nend_header\ninf 1 2\n1 2 3\n", r"bad\.ply:10: list 'v': bad item count"),
        ("ply\nformat ascii 1.0\nelement face 1\nproperty list uchar int v\nelement vertex 1\nproperty float x\n"
         "property float y\nproperty float z\nend_header\nnan 1 2\n1 2 3\n", r"bad\.ply:10: list 'v': bad item count"),
    ],
)  # fmt: skip
def test_bad_ply_values_name_file_and_line(tmp_path, text: str, message: str) -> None:
    path = tmp_path / "bad.ply"
    path.write_text(text)
    with pytest.raises(InputError, match=message):
        read_ply(path)


def test_binary_ply_with_non_finite_or_negative_counts(tmp_path) -> None:
    head = b"ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty double x\nproperty double y\n"
    head += b"property double z\nend_header\n"
    path = tmp_path / "nan.ply"
    path.write_bytes(head + struct.pack("<6d", 1, 2, 3, 4, float("nan"), 6))
    with pytest.raises(InputError, match=r"nan\.ply: vertex 1 has y = nan"):
        read_ply(path)
    faces = b"ply\nformat binary_little_endian 1.0\nelement face 3\nproperty list char int v\nelement vertex 1\n"
    faces += b"property float x\nproperty float y\nproperty float z\nend_header\n"
    path.write_bytes(faces + struct.pack("<b", -1) + b"\x00" * 40)  # a signed count of -1 would step backwards
    with pytest.raises(InputError, match=r"record 0 of the 'face' element: list 'v' has -1 items"):
        read_ply(path)


def test_a_comment_naming_end_header_does_not_end_the_header(tmp_path) -> None:
    path = tmp_path / "commented.ply"
    path.write_text(HEAD.replace("format ascii 1.0\n", "format ascii 1.0\ncomment written before end_header\n")
                    + "1 2 3\n4 5 6\n")  # fmt: skip
    cloud = read_ply(path)
    assert cloud.points.tolist() == [[1, 2, 3], [4, 5, 6]] and cloud.comments == ("written before end_header",)


def test_write_ply_refuses_what_read_ply_would(tmp_path) -> None:
    with pytest.raises(ValueError, match="finite numbers that a PLY double holds"):
        write_ply(tmp_path / "x.ply", np.array([[0.0, np.nan, 1.0]]), dtype="float64")
    with pytest.raises(ValueError, match="finite numbers that a PLY float holds"):
        write_ply(tmp_path / "x.ply", np.array([[0.0, 1e39, 1.0]]))  # inf as float32


# ---- reconstruction -----------------------------------------------------------------------------------------
def _tops(heights: np.ndarray, w: float = 0.1) -> np.ndarray:
    """Points spread over each post's top (10 × 10 per post)."""
    g = (np.arange(10) + 0.5) / 10 * w
    rows, cols = heights.shape
    return np.array(
        [
            (r * w + x, c * w - cols * w / 2 + y, heights[r, c])
            for r in range(rows)
            for c in range(cols)
            for x in g
            for y in g
        ]
    )


def test_a_cloud_with_a_point_at_1e38_makes_no_field_of_absurd_posts(tmp_path) -> None:
    heights = np.full((3, 2), 0.1)
    heights[1, 1] = 1e38
    path = tmp_path / "z.ply"
    write_ply(path, _tops(heights))  # float32, as a scanner writes: 1e38 fits
    cloud = read_ply(path)
    with pytest.raises(ReconstructionError, match=r"row 1, column 1 would be 9\.99\d*e\+37 m, above the 5\.0 m limit"):
        reconstruct(cloud, PostGrid(3, 2))  # was a field with a 5e37 m post
    out = tmp_path / "field.csv"
    with pytest.raises(InputError, match=r"z\.ply: the post at row 1, column 1 would be"):
        _run("terrain", "import-ply", str(path), "--rows", "3", "--cols", "2", "--out", str(out))
    assert not out.exists()
    tall = reconstruct(cloud, PostGrid(3, 2, limits=FieldLimits(max_height_m=1e39)))
    assert tall.field.heights_m[1, 1] == pytest.approx(1e38, rel=1e-6)


def test_a_cloud_far_below_the_floor_is_refused_not_clipped() -> None:
    with pytest.raises(ReconstructionError, match=r"further below the floor than a post may be tall"):
        reconstruct(_tops(np.full((2, 2), -1e6)), PostGrid(2, 2))
    assert reconstruct(_tops(np.full((2, 2), -0.01)), PostGrid(2, 2)).field.heights_m.max() == 0.0, "noise: clipped"


def test_reconstruction_with_absurd_coordinates_warns_of_nothing() -> None:
    points = np.vstack([_tops(np.full((2, 2), 0.1)), [[1e308, -1e308, 0.0], [np.nan, 0, 0], [0.05, -0.05, 1e300]]])
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # overflow in the frame change or an invalid cast to a cell index
        result = reconstruct(points, PostGrid(2, 2, yaw_rad=0.3), ReconstructConfig(fill="floor"))
    assert result.field.heights_m.max() <= 0.1  # the far points lie on no post


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"rows": 10**6, "cols": 10**6}, r"the grid would be 1000000 × 1000000 posts, more than the limit"),
        ({"rows": 2, "cols": 2, "origin_m": (0.0, float("nan"), 0.0)}, r"origin must be three finite numbers"),
        ({"rows": 2, "cols": 2, "yaw_rad": float("inf")}, r"yaw must be a finite number"),
        ({"rows": 2, "cols": 2, "post_width_m": 0.0}, r"post width must be positive and finite"),
        ({"rows": 2.5, "cols": 2}, r"at least one row and column \(whole numbers\)"),
    ],
)
def test_post_grid_refuses_absurd_grids(kwargs: dict[str, object], message: str) -> None:
    with pytest.raises(ValueError, match=message):
        PostGrid(**kwargs)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="height unit must be a finite number > 0"):
        ReconstructConfig(unit_m=0.0)


def test_cli_export_png_of_an_absurd_csv_names_the_line(tmp_path) -> None:
    src = tmp_path / "wall.csv"
    src.write_text("0.1,0.1\n0.1,1e308\n")
    with pytest.raises(InputError, match=r"wall\.csv:2:5: field 2: height 1e\+308 m is above"):
        _run("terrain", "export-png", str(src), "--out", str(tmp_path / "wall.png"))
    write_csv(generate("random", 1, FieldConfig()), src)
    assert _run("terrain", "export-png", str(src), "--out", str(tmp_path / "ok.png")) == 0
