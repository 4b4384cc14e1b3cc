"""Interop: ARFF export, height-map PNG and PLY point-cloud import (the reconstruction tested on a simulated
scan), standalone MJCF export, and the command-line handlers."""

from __future__ import annotations

import csv
import dataclasses
import io
import math
import struct
from pathlib import Path

import mujoco
import numpy as np
import pytest

from planlearn.cli.main import build_parser
from planlearn.errors import InputError
from planlearn.interop.arff import quote, write_arff
from planlearn.interop.heightmap import HeightMapConfig, read_heightmap, write_heightmap
from planlearn.interop.mjcf import export_biped_scene, export_terrain_scene
from planlearn.interop.ply import read_ply, write_ply
from planlearn.interop.pointcloud import PostGrid, ReconstructConfig, ReconstructionError, compare, reconstruct
from planlearn.interop.scan import FULL_RESOLUTION, ring_poses, scan_field
from planlearn.terrain.cloning.collect import header
from planlearn.terrain.world.rover import ACTION_NAMES
from planlearn.terrain.world.stepfield import FieldConfig, StepField, generate, read_csv, write_csv


# ---- ARFF ---------------------------------------------------------------------------------------------------
def _examples_csv(path: Path, rows: int = 6) -> np.ndarray:
    """An examples CSV with the real header; every third row misses its first feature. Returns the features."""
    names = header()
    n_feat = len(names) - 3
    X = np.random.default_rng(0).normal(size=(rows, n_feat))
    X[::3, 0] = np.nan
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(names)
        for i, row in enumerate(X):
            cells = ["" if math.isnan(v) else repr(float(v)) for v in row]
            w.writerow(["fields/a, b.csv" if i < 3 else "random-s1", i % 3, *cells, ACTION_NAMES[i % 8]])
    return X


def _read_arff(path: Path) -> tuple[str, list[tuple[str, str]], list[list[str]]]:
    """A small ARFF reader for the test: relation, (name, type) attributes, data rows as strings."""
    relation, attributes, rows, in_data = "", [], [], False
    for line in path.read_text().splitlines():
        if not line.strip() or line.startswith("%"):
            continue
        if in_data:
            rows.append(next(csv.reader(io.StringIO(line), quotechar="'", escapechar="\\")))
        elif line.upper().startswith("@RELATION"):
            relation = line.split(None, 1)[1]
        elif line.upper().startswith("@ATTRIBUTE"):
            name, kind = line.split(None, 2)[1:]
            attributes.append((name, kind))
        elif line.upper().startswith("@DATA"):
            in_data = True
    return relation, attributes, rows


def test_arff_export_parses_back_with_scipy(tmp_path) -> None:
    from scipy.io import arff

    src, out = tmp_path / "examples.csv", tmp_path / "examples.arff"
    X = _examples_csv(src)
    summary = write_arff(src, out)
    assert (summary.rows, summary.missing) == (6, 2)
    data, meta = arff.loadarff(out)
    assert meta.name == "planlearn-terrain-examples"
    names = header()[2:-1]
    assert meta.names() == [*names, "action"]
    assert all(meta[n][0] == "numeric" for n in names)
    kind, values = meta["action"]
    assert kind == "nominal" and tuple(values) == ACTION_NAMES  # all eight, fixed order: headers always agree
    got = np.column_stack([data[n] for n in names])
    np.testing.assert_array_equal(got, X)  # exact floats; NaN (missing, written ?) where the CSV cell was empty
    assert [a.decode() for a in data["action"]] == [ACTION_NAMES[i % 8] for i in range(6)]


def test_arff_ids_are_quoted_strings(tmp_path) -> None:
    from planlearn.terrain.learning.examples import read_examples

    src, out = tmp_path / "examples.csv", tmp_path / "ids.arff"
    _examples_csv(src)
    write_arff(read_examples(src), out, relation="my run", include_ids=True)
    relation, attributes, rows = _read_arff(out)
    assert relation == "'my run'"
    assert attributes[:2] == [("field", "STRING"), ("step", "NUMERIC")]
    assert rows[0][:2] == ["fields/a, b.csv", "0"] and rows[0][2] == "?" and len(rows[0]) == len(attributes)
    assert quote("it's") == "'it\\'s'" and quote("?") == "'?'" and quote("forward-left") == "forward-left"


def test_arff_export_of_a_bad_csv_names_the_line(tmp_path) -> None:
    src = tmp_path / "bad.csv"
    _examples_csv(src)
    lines = src.read_text().splitlines()
    lines[2] = lines[2].rsplit(",", 1)[0] + ",fly"
    src.write_text("\n".join(lines) + "\n")
    with pytest.raises(InputError, match=r"bad\.csv:3:\d+: unknown action 'fly'"):
        write_arff(src, tmp_path / "x.arff")


# ---- height-map PNG -----------------------------------------------------------------------------------------
def _field() -> StepField:
    return generate("random", 7, FieldConfig(rows_per_pallet=5, cols=4))


def test_png_round_trip_and_orientation(tmp_path) -> None:
    field = _field()
    png = tmp_path / "map.png"
    write_heightmap(field, png, height_scale_m=0.001, pixels_per_post=3)
    assert read_heightmap(png, HeightMapConfig(height_scale_m=0.001, pixels_per_post=3)) == field
    # "map": row 0 (the first along travel) is the image's left column; column 0 (the robot's right) its bottom
    one = StepField(np.pad([[0.3]], ((0, 3), (0, 2))))
    write_heightmap(one, png)
    from PIL import Image

    pixels = np.asarray(Image.open(png))
    assert pixels.shape == (3, 4) and pixels[2, 0] == 300 and pixels.sum() == 300
    rows = read_heightmap(png, HeightMapConfig(height_scale_m=0.001, orientation="rows"))
    assert rows.heights_m.shape == (3, 4) and rows.heights_m[2, 0] == 0.3


def test_png_8_bit_min_max_and_quantised(tmp_path) -> None:
    from PIL import Image

    png = tmp_path / "grey8.png"
    Image.fromarray(np.array([[0, 128, 255]], dtype=np.uint8)).save(png)
    field = read_heightmap(png, HeightMapConfig(max_height_m=0.2, orientation="rows"))
    np.testing.assert_allclose(field.heights_m, [[0.0, 0.2 * 128 / 255, 0.2]])
    snapped = read_heightmap(png, HeightMapConfig(max_height_m=0.2, orientation="rows", unit_m=0.05))
    assert snapped.heights_m.tolist() == [[0.0, 0.1, 0.2]]


def test_bad_images_name_the_file(tmp_path) -> None:
    from PIL import Image

    cfg = HeightMapConfig(height_scale_m=0.001)
    text = tmp_path / "notes.png"
    text.write_text("not an image")
    with pytest.raises(InputError, match=r"notes\.png: not an image"):
        read_heightmap(text, cfg)
    colour = tmp_path / "colour.png"
    Image.fromarray(np.array([[[255, 0, 0]]], dtype=np.uint8)).save(colour)
    with pytest.raises(InputError, match=r"colour\.png: a colour image"):
        read_heightmap(colour, cfg)
    odd = tmp_path / "odd.png"
    Image.fromarray(np.zeros((4, 5), dtype=np.uint8)).save(odd)
    with pytest.raises(InputError, match=r"odd\.png: the image is 5 × 4 pixels"):
        read_heightmap(odd, HeightMapConfig(height_scale_m=0.001, pixels_per_post=2))
    with pytest.raises(InputError, match="no such image"):
        read_heightmap(tmp_path / "missing.png", cfg)


# ---- PLY ----------------------------------------------------------------------------------------------------
def test_ply_round_trips_ascii_and_binary(tmp_path) -> None:
    pts = np.random.default_rng(1).normal(size=(50, 3))
    intensity = np.arange(50.0)
    for binary in (True, False):
        path = tmp_path / f"c{binary}.ply"
        write_ply(path, pts, binary=binary, dtype="float64", properties={"intensity": intensity}, comments=["hi"])
        cloud = read_ply(path)
        np.testing.assert_array_equal(cloud.points, pts)
        np.testing.assert_array_equal(cloud.properties["intensity"], intensity)
        assert cloud.comments == ("hi",)
    write_ply(tmp_path / "f32.ply", pts)  # float32, as scanners write
    np.testing.assert_allclose(read_ply(tmp_path / "f32.ply").points, pts, rtol=1e-6)


def test_ply_with_faces_and_big_endian(tmp_path) -> None:
    # ASCII mesh: faces (a list property) after the vertices
    ascii_mesh = tmp_path / "mesh.ply"
    ascii_mesh.write_text(
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
        "property uchar red\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
        "0 0 0 255\n1 0 0 0\n0 1 0.5 7\n3 0 1 2\n"
    )
    cloud = read_ply(ascii_mesh)
    assert cloud.points.tolist() == [[0, 0, 0], [1, 0, 0], [0, 1, 0.5]] and cloud.properties["red"].tolist()[0] == 255
    # binary big-endian with a list element *before* the vertices, which must be stepped over
    head = (
        b"ply\nformat binary_big_endian 1.0\ncomment from a scanner\nelement camera 2\nproperty list uchar float k\n"
        b"element vertex 2\nproperty double x\nproperty double y\nproperty double z\nend_header\n"
    )
    cams = struct.pack(">Bff", 2, 1.0, 2.0) + struct.pack(">B", 0)
    verts = struct.pack(">6d", 1, 2, 3, 4, 5, 6)
    (tmp_path / "be.ply").write_bytes(head + cams + verts)
    be = read_ply(tmp_path / "be.ply")
    assert be.points.tolist() == [[1, 2, 3], [4, 5, 6]] and be.comments == ("from a scanner",)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("plx\n", r"bad\.ply:1: not a PLY file"),
        ("ply\nformat ascii 1.0\nelement vertex 1\nproperty float3 x\nend_header\n", r"bad\.ply:4: unknown property"),
        ("ply\nformat ascii 2.0\nend_header\n", r"bad\.ply:2: PLY version"),
        ("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n1 2\n",
         r"bad\.ply:3: the vertex element has no 'z'"),
        ("ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\n"
         "end_header\n1 2 3\n1 2 x3\n", r"bad\.ply:9: value 3: 'x3' is not a number"),
        ("ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\n"
         "end_header\n1 2 3\n1 2\n", r"bad\.ply:9: 2 values, but a vertex has 3"),
        ("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
         "end_header\n1 2 3\n", r"bad\.ply:8: the file ends after 1 of the 3 'vertex' lines"),
        ("ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
         "property float z\nend_header\n\x00\x00", r"bad\.ply: truncated binary PLY"),
        ("ply\nformat ascii 1.0\nelement vertex 1\n", r"bad\.ply: the PLY header has no 'end_header'"),
    ],
)  # fmt: skip
def test_bad_ply_files_name_file_and_line(tmp_path, text: str, message: str) -> None:
    path = tmp_path / "bad.ply"
    path.write_bytes(text.encode("latin-1"))
    with pytest.raises(InputError, match=message):
        read_ply(path)


# ---- reconstruction from a simulated scan ---------------------------------------------------------------------
def test_reconstruction_from_a_simulated_range_scan(tmp_path) -> None:
    """Generate a field, scan it with the rover's range imager (1 cm range noise) from 12 poses around it, write
    the points as PLY, reconstruct the post grid and compare with the generated heights."""
    config = FieldConfig(max_units=6)
    field = generate("random", 3, config)
    imager = dataclasses.replace(FULL_RESOLUTION, noise_sd_m=0.01)
    points = scan_field(field, ring_poses(field, per_side=3), imager, seed=0)
    write_ply(tmp_path / "scan.ply", points)  # float32 binary, as a scanner would write it
    cloud = read_ply(tmp_path / "scan.ply")
    result = reconstruct(cloud, PostGrid.of(field), ReconstructConfig(unit_m=config.unit_m))
    err = compare(result, field, config.unit_m)
    print("\n" + err.markdown())
    assert err.seen_fraction >= 0.95
    assert err.seen_within_half_unit >= 0.95
    # unquantised, the seen posts' heights are within a few millimetres (median of 1 cm noise over many points)
    raw = reconstruct(cloud, PostGrid.of(field))
    assert compare(raw, field, config.unit_m).seen_rms_m < 0.01


def test_reconstruction_frame_and_fill_rules() -> None:
    field = StepField(np.array([[0.1, 0.2], [0.0, 0.05]]))
    # a dense grid of points on each post's top, with post (1, 1) left out (unseen)
    g = (np.arange(10) + 0.5) / 10 * 0.1
    pts = [
        (r * 0.1 + x, c * 0.1 - 0.1 + y, field.heights_m[r, c])
        for r in range(2) for c in range(2) if (r, c) != (1, 1) for x in g for y in g
    ]  # fmt: skip
    pts = np.array(pts)
    # the same cloud seen in a frame where the field sits at (5, -2, 1) and is turned by 30°
    yaw, origin = math.radians(30), np.array([5.0, -2.0, 1.0])
    rot = np.array([[math.cos(yaw), -math.sin(yaw), 0], [math.sin(yaw), math.cos(yaw), 0], [0, 0, 1]])
    moved = pts @ rot.T + origin
    grid = PostGrid(2, 2, 0.1, tuple(origin), yaw)
    nearest = reconstruct(moved, grid)
    assert nearest.seen.tolist() == [[True, True], [True, False]]
    assert nearest.field.heights_m[1, 1] in (0.2, 0.0)  # a nearest seen post (both at distance 1)
    np.testing.assert_allclose(nearest.field.heights_m[[0, 0, 1], [0, 1, 0]], [0.1, 0.2, 0.0])
    assert reconstruct(moved, grid, ReconstructConfig(fill="floor")).field.heights_m[1, 1] == 0.0
    with pytest.raises(ReconstructionError, match="1 of 4 posts are unseen"):
        reconstruct(moved, grid, ReconstructConfig(fill="error"))
    with pytest.raises(ReconstructionError, match="check its origin"):
        reconstruct(pts, grid)  # the frame does not match the cloud


# ---- standalone MJCF ----------------------------------------------------------------------------------------
def _load_and_step(path: Path, steps: int = 300) -> mujoco.MjModel:
    model = mujoco.MjModel.from_xml_path(str(path))
    data = mujoco.MjData(model)
    mujoco.mj_step(model, data, steps)
    assert data.warning.number.sum() == 0, [w for w in mujoco.mjtWarning if data.warning.number[int(w)]][:3]
    assert np.isfinite(data.qpos).all()
    return model


def test_biped_scene_exports_standalone(tmp_path, monkeypatch) -> None:
    from planlearn.gait.robots.robot import Biped, BipedConfig

    plain = export_biped_scene(tmp_path / "biped")
    perturbed = export_biped_scene(tmp_path / "heavy", BipedConfig(mass_scale=1.2, friction_scale=0.8))
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)  # nothing resolves against the package's model directory or the old cwd
    assert sorted(p.name for p in plain.parent.iterdir()) == ["biped.xml", "scene.xml"]
    _load_and_step(plain)
    model = _load_and_step(perturbed)
    assert sorted(p.name for p in perturbed.parent.iterdir()) == ["scene.xml"]
    simulated = Biped(BipedConfig(mass_scale=1.2, friction_scale=0.8)).model
    for name in ("body_mass", "body_inertia", "geom_friction", "actuator_gainprm", "actuator_biasprm"):
        # MuJoCo's XML writer prints 6 significant digits
        np.testing.assert_allclose(getattr(model, name), getattr(simulated, name), rtol=1e-5, err_msg=name)


def test_terrain_scene_exports_standalone(tmp_path, monkeypatch) -> None:
    scene = export_terrain_scene(_field(), tmp_path / "terrain")
    monkeypatch.chdir(tmp_path)
    _load_and_step(scene, 100)


# ---- the command-line handlers --------------------------------------------------------------------------------
def _run(*argv: str) -> int:
    args = build_parser().parse_args(list(argv))
    return args.handler(args)


def test_cli_handlers_end_to_end(tmp_path, capsys) -> None:
    field = generate("random", 2, FieldConfig())
    src = tmp_path / "field.csv"
    write_csv(field, src)
    png, back = tmp_path / "map.png", tmp_path / "back.csv"
    assert _run("terrain", "export-png", str(src), "--out", str(png)) == 0
    assert _run("terrain", "import-png", str(png), "--height-scale-m", "0.001", "--cubic", "half",
                "--out", str(back)) == 0  # fmt: skip
    assert read_csv(back) == field
    cloud, rebuilt = tmp_path / "scan.ply", tmp_path / "rebuilt.csv"
    assert _run("terrain", "scan-ply", str(src), "--out", str(cloud), "--per-side", "2") == 0
    assert _run("terrain", "import-ply", str(cloud), "--rows", "12", "--cols", "12", "--cubic", "half",
                "--out", str(rebuilt), "--truth", str(src)) == 0  # fmt: skip
    assert "| posts | seen |" in capsys.readouterr().out
    with pytest.raises(InputError, match=r"scan\.ply: no post has"):
        _run("terrain", "import-ply", str(cloud), "--rows", "3", "--cols", "3", "--origin", "50", "0", "0",
             "--out", str(tmp_path / "none.csv"))  # fmt: skip
    examples = tmp_path / "examples.csv"
    _examples_csv(examples)
    assert _run("terrain", "export-arff", "--data", str(examples), "--out", str(tmp_path / "e.arff")) == 0
    assert _run("gait", "export-scene", "--out", str(tmp_path / "scene")) == 0
    assert (tmp_path / "scene" / "biped.xml").exists()
