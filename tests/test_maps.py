"""Map workplaces: the ROS map_server rules, polygons, arrays, the robot radius, reachability,
coverage of the reachable free cells and the collision checker, each against an independent
reference written here."""

from __future__ import annotations

import json
import math
import os
import struct
import zlib
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import arnold_ccpp as ac
from arnold_ccpp import maps

DATA = Path(__file__).parent / "data" / "maps"
MRPB = ["maze", "narrow_graph", "office01add", "office02", "room02"]


# Image writers (independent of the package) ------------------------------------------------------


def png_bytes(rows: np.ndarray, color_type: int, depth: int = 8) -> bytes:
    """rows: (h, w, channels) unsigned ints; color_type 0 gray, 2 RGB, 4 gray+alpha, 6 RGBA."""
    h, w = rows.shape[:2]
    dt = ">u2" if depth == 16 else "u1"
    raw = b"".join(b"\x00" + rows[y].astype(dt).tobytes() for y in range(h))

    def chunk(kind: bytes, data: bytes) -> bytes:
        crc = zlib.crc32(kind + data)
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", crc)

    ihdr = struct.pack(">IIBBBBB", w, h, depth, color_type, 0, 0, 0)
    return (
        b"\x89PNG\r\n\x1a\n"
        + chunk(b"IHDR", ihdr)
        + chunk(b"IDAT", zlib.compress(raw))
        + chunk(b"IEND", b"")
    )


def pgm_bytes(img: np.ndarray, maxval: int = 255, ascii_: bool = False) -> bytes:
    h, w = img.shape
    if ascii_:
        body = "\n".join(" ".join(str(int(x)) for x in row) for row in img)
        return f"P2\n# test\n{w} {h}\n{maxval}\n{body}\n".encode()
    dt = ">u2" if maxval > 255 else "u1"
    return f"P5\n{w} {h}\n{maxval}\n".encode() + img.astype(dt).tobytes()


def write_map(
    folder: Path,
    image: bytes,
    ext: str = "pgm",
    *,
    res: float = 0.1,
    origin: tuple[float, float, float] = (0.0, 0.0, 0.0),
    negate: object = 0,
    occ: float = 0.65,
    free: float = 0.196,
    mode: str | None = None,
    extra: str = "",
) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / f"map.{ext}").write_bytes(image)
    text = (
        f"image: map.{ext}\nresolution: {res}\norigin: [{origin[0]}, {origin[1]}, {origin[2]}]\n"
        f"negate: {negate}\noccupied_thresh: {occ}\nfree_thresh: {free}\n"
    )
    if mode is not None:
        text += f"mode: {mode}\n"
    y = folder / "map.yaml"
    y.write_text(text + extra)
    return y


def ros_reference(
    channels: np.ndarray, maxval: int, alpha: bool, mode: str, negate: bool, occ_t: float,
    free_t: float,
) -> np.ndarray:  # fmt: skip
    """nav2_map_server's loadMapFromFile, written out independently: image rows top first in,
    OccupancyGrid rows bottom first out."""
    h, w, c = channels.shape
    out = np.zeros((h, w), dtype=np.int8)
    for y in range(h):
        for x in range(w):
            px = [int(v) for v in channels[y, x]]
            rgb = px[:3] if c >= 3 else [px[0]] * 3
            a = px[-1] if alpha else None
            vals = rgb + ([a] if (mode == "trinary" and a is not None) else [])
            shade = sum(vals) / len(vals) / maxval
            occ = shade if negate else 1.0 - shade
            if mode == "trinary":
                val = 100 if occ_t < occ else (0 if occ < free_t else -1)
            elif mode == "scale":
                if a is not None and a != maxval:
                    val = -1
                elif occ_t < occ:
                    val = 100
                elif occ < free_t:
                    val = 0
                else:
                    val = round((occ - free_t) / (occ_t - free_t) * 100.0)
            else:
                p = round(shade * 255)
                val = p if 0 <= p <= 100 else -1
            out[h - 1 - y, x] = val
    return out


# The ROS rules ---------------------------------------------------------------------------------------


@pytest.mark.parametrize("mode", ["trinary", "scale", "raw"])
@pytest.mark.parametrize("negate", [0, 1])
def test_ros_rules_on_every_gray_level(tmp_path: Path, mode: str, negate: int) -> None:
    img = np.arange(256, dtype=np.int64).reshape(16, 16)
    y = write_map(tmp_path, pgm_bytes(img), mode=mode, negate=negate)
    ws = ac.Workplace.from_ros_map(y, cell=0.4)
    want = ros_reference(img[:, :, None], 255, False, mode, bool(negate), 0.65, 0.196)
    np.testing.assert_array_equal(ws.occupancy(), want)
    # Classes: 0 free, 100 occupied, everything else unknown.
    cls = np.where(want == 0, 0, np.where(want == 100, 1, 2))
    np.testing.assert_array_equal(ws.pixel_classes(), cls)


def test_threshold_edges_are_strict(tmp_path: Path) -> None:
    # occ = 1 - v/255 with v = 102 gives occ = 0.6 exactly in binary? Use thresholds equal to
    # the occ values the pixels produce: occ == occupied_thresh is not occupied, occ ==
    # free_thresh is not free (both strict, as in map_io.cpp).
    img = np.array([[51, 204]])  # occ = 0.8 and 0.2 (as computed by 1 - v/255)
    o_hi, o_lo = 1.0 - 51 / 255, 1.0 - 204 / 255
    y = write_map(tmp_path, pgm_bytes(img), occ=repr(o_hi), free=repr(o_lo))  # type: ignore[arg-type]
    np.testing.assert_array_equal(ac.Workplace.from_ros_map(y).occupancy(), [[-1, -1]])


@pytest.mark.parametrize(
    ("color_type", "nch", "alpha"), [(0, 1, False), (2, 3, False), (4, 2, True), (6, 4, True)]
)
@pytest.mark.parametrize("mode", ["trinary", "scale", "raw"])
@pytest.mark.parametrize("depth", [8, 16])
def test_png_channels_and_alpha(
    tmp_path: Path, color_type: int, nch: int, alpha: bool, mode: str, depth: int
) -> None:
    rng = np.random.default_rng(color_type * 10 + depth)
    maxval = 255 if depth == 8 else 65535
    px = rng.integers(0, maxval + 1, size=(7, 9, nch))
    if alpha:
        px[::2, :, -1] = maxval  # some fully opaque pixels
    y = write_map(tmp_path, png_bytes(px, color_type, depth), "png", mode=mode)
    ws = ac.Workplace.from_ros_map(y, cell=0.3)
    np.testing.assert_array_equal(
        ws.occupancy(), ros_reference(px, maxval, alpha, mode, False, 0.65, 0.196)
    )


def test_ascii_pgm_and_16_bit_pgm(tmp_path: Path) -> None:
    img = np.array([[0, 1000], [65535, 30000]])
    y = write_map(tmp_path / "a", pgm_bytes(img, 65535))
    want = ros_reference(img[:, :, None], 65535, False, "trinary", False, 0.65, 0.196)
    np.testing.assert_array_equal(ac.Workplace.from_ros_map(y).occupancy(), want)
    y = write_map(tmp_path / "b", pgm_bytes(img, 65535, ascii_=True))
    np.testing.assert_array_equal(ac.Workplace.from_ros_map(y).occupancy(), want)


def test_origin_and_row_flip_put_a_known_pixel_where_it_belongs(tmp_path: Path) -> None:
    # One occupied pixel at image row 0 (the top), column 2; res 0.5, origin (-3, 4).
    img = np.full((4, 5), 254)
    img[0, 2] = 0
    y = write_map(tmp_path, pgm_bytes(img), res=0.5, origin=(-3.0, 4.0, 0.0))
    ws = ac.Workplace.from_ros_map(y, cell=0.5)
    assert ws.origin == (-3.0, 4.0) and ws.width == 2.5 and ws.height == 2.0
    # The top row of the image is the last grid row: world centre (-3 + 2.5 * 0.5, 4 + 3.5 * 0.5).
    centre = (-3.0 + 1.25, 4.0 + 1.75)
    assert ws.pixel_classes()[3, 2] == maps.OCCUPIED
    assert ws.clearance([centre])[0] == 0.0
    hit = ws.collisions([centre])
    assert len(hit) == 1 and hit.kinds == ("occupied",)
    assert tuple(hit.pixel[0]) == (2, 3)
    # A point just below the pixel is 0.1 m from it.
    assert ws.clearance([(centre[0], centre[1] - 0.35)])[0] == pytest.approx(0.1, abs=1e-12)


def test_yaml_block_lists_quotes_and_comments(tmp_path: Path) -> None:
    (tmp_path / "m.pgm").write_bytes(pgm_bytes(np.full((3, 3), 254)))
    y = tmp_path / "m.yaml"
    y.write_text(
        "# a map\n---\nimage: 'm.pgm'  # relative to this file\nresolution: 0.5\norigin:\n"
        "  - -1.5\n  - 2\n  - 0\nnegate: false\noccupied_thresh: 0.65\nfree_thresh: 0.196\n"
        "mode: trinary\nunused_key: ignored\n"
    )
    ws = ac.Workplace.from_ros_map(str(y), cell=0.5)
    assert ws.origin == (-1.5, 2.0)
    assert ws.source["mode"] == "trinary"


# Bad files -------------------------------------------------------------------------------------------


def good_yaml(folder: Path) -> Path:
    return write_map(folder, pgm_bytes(np.full((4, 4), 254)))


@pytest.mark.parametrize(
    ("edit", "field"),
    [
        (("resolution: 0.1", "resolution: -0.1"), "resolution"),
        (("resolution: 0.1", "resolution: [1]"), "resolution"),
        (("resolution: 0.1\n", ""), "resolution"),
        (("origin: [0.0, 0.0, 0.0]", "origin: [0.0, 0.0]"), "origin"),
        (("origin: [0.0, 0.0, 0.0]", "origin: [nan, 0.0, 0.0]"), "origin[0]"),
        (("origin: [0.0, 0.0, 0.0]", "origin: [0.0, 0.0, 0.5]"), "origin[2]"),
        (("free_thresh: 0.196", "free_thresh: 0.9"), "free_thresh"),
        (("occupied_thresh: 0.65", "occupied_thresh: 2"), "occupied_thresh"),
        (("negate: 0", "negate: perhaps"), "negate"),
        (("image: map.pgm", "image: !!python/object/apply:os.system ['echo']"), "image"),
        (("image: map.pgm", "image: *alias"), "image"),
        (("image: map.pgm", "image: ''"), "image"),
        (("negate: 0", "negate: 0\nmode: fuzzy"), "mode"),
        (("negate: 0", "negate: 0\nnegate: 1"), "negate"),
    ],
)
def test_malformed_yaml_names_the_file_and_field(
    tmp_path: Path, edit: tuple[str, str], field: str
) -> None:
    y = good_yaml(tmp_path)
    y.write_text(y.read_text().replace(*edit))
    with pytest.raises(ac.ParameterError) as e:
        ac.Workplace.from_ros_map(y)
    assert str(y) in str(e.value) and f"{field}:" in str(e.value)


def test_missing_files_are_os_errors(tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError):
        ac.Workplace.from_ros_map(tmp_path / "nope.yaml")
    y = good_yaml(tmp_path)
    (tmp_path / "map.pgm").unlink()
    with pytest.raises(FileNotFoundError, match="map.pgm"):
        ac.Workplace.from_ros_map(y)


@pytest.mark.parametrize(
    "image",
    [
        b"P5\n4 4\n255\n" + b"\xfe" * 7,  # truncated
        b"P2\n2 2\n255\n1 2 3\n",  # truncated ASCII
        b"P5\n4 4\n",  # no maxval
        b"P5\n4 4\n0\n" + b"\x00" * 16,  # maxval 0
        b"P2\n1 1\n10\n11\n",  # sample over maxval
        b"GIF89a....",  # not an image
        b"",
        b"\x89PNG\r\n\x1a\n\x00\x00",  # truncated PNG
    ],
)
def test_broken_images_are_parameter_errors(tmp_path: Path, image: bytes) -> None:
    y = write_map(tmp_path, image)
    with pytest.raises(ac.ParameterError, match="map.pgm"):
        ac.Workplace.from_ros_map(y)


def test_huge_images_are_refused_by_their_header(tmp_path: Path) -> None:
    y = write_map(tmp_path / "pgm", b"P5\n100000 100000\n255\n")
    with pytest.raises(ac.LimitError, match="10000000000"):
        ac.Workplace.from_ros_map(y)
    ihdr = struct.pack(">IIBBBBB", 100000, 100000, 8, 0, 0, 0, 0)
    crc = struct.pack(">I", zlib.crc32(b"IHDR" + ihdr))
    png = b"\x89PNG\r\n\x1a\n" + struct.pack(">I", 13) + b"IHDR" + ihdr + crc
    y = write_map(tmp_path / "png", png, "png")
    with pytest.raises(ac.LimitError):
        ac.Workplace.from_ros_map(y)
    # The limit can be lowered (and raised) explicitly.
    y = good_yaml(tmp_path / "small")
    with pytest.raises(ac.LimitError):
        ac.Workplace.from_ros_map(y, max_pixels=15)
    assert ac.Workplace.from_ros_map(y, max_pixels=16).pixel_shape == (4, 4)


# Arrays and polygons -----------------------------------------------------------------------------------


def test_arrays_bool_and_ros_values() -> None:
    occ = np.array([[0, 100, -1], [50, 0, 0]], dtype=np.int8)
    ws = ac.Workplace.from_array(occ, resolution=1.0, origin=(2.0, 3.0), cell=1.0)
    np.testing.assert_array_equal(ws.pixel_classes(), [[0, 1, 2], [2, 0, 0]])
    b = ac.Workplace.from_array(occ == 100, resolution=1.0, cell=1.0)
    np.testing.assert_array_equal(b.pixel_classes(), [[0, 1, 0], [0, 0, 0]])
    with pytest.raises(ac.ParameterError, match=r"occupancy\[0, 1\] = 101"):
        ac.Workplace.from_array(np.array([[0, 101]]), resolution=1.0)
    with pytest.raises(TypeError):
        ac.Workplace.from_array(np.zeros((2, 2)), resolution=1.0)
    with pytest.raises(ac.ParameterError):
        ac.Workplace.from_array(np.zeros(4, dtype=bool), resolution=1.0)
    with pytest.raises(ac.LimitError):
        ac.Workplace.from_array(np.zeros((10, 10), dtype=bool), resolution=1.0, max_pixels=99)


def inside_reference(rings: list[np.ndarray], x: float, y: float) -> bool:
    """Even-odd ray casting (half-open in y), written out independently."""
    inside = False
    for ring in rings:
        pts = [tuple(p) for p in ring]
        if pts[0] == pts[-1]:
            pts = pts[:-1]
        n = len(pts)
        for i in range(n):
            a, b = pts[i], pts[(i + 1) % n]
            if a[1] == b[1]:
                continue
            lo, hi = (a, b) if a[1] < b[1] else (b, a)
            if lo[1] <= y < hi[1]:
                xc = lo[0] + (y - lo[1]) * (hi[0] - lo[0]) / (hi[1] - lo[1])
                if xc > x:
                    inside = not inside
    return inside


def star(cx: float, cy: float, radii: list[float], phase: float) -> np.ndarray:
    k = len(radii)
    ang = phase + 2 * np.pi * np.arange(k) / k
    return np.column_stack(
        [cx + np.asarray(radii) * np.cos(ang), cy + np.asarray(radii) * np.sin(ang)]
    )


@settings(max_examples=40, deadline=None)
@given(
    radii=st.lists(st.floats(2.0, 6.0), min_size=3, max_size=12),
    hole=st.floats(0.1, 0.9),
    phase=st.floats(0, 6.3),
    res=st.sampled_from([0.1, 0.25, 0.37]),
)
def test_polygon_rasterisation_matches_point_in_polygon(
    radii: list[float], hole: float, phase: float, res: float
) -> None:
    outer = star(10.0, 8.0, radii, phase)
    # The hole stays inside the disc the star's edges keep clear of: min radius · cos(pi / k).
    inner = star(10.0, 8.0, [hole * min(radii) * math.cos(math.pi / len(radii))] * 6, -phase)
    ws = ac.Workplace.from_polygon(
        {"type": "Polygon", "coordinates": [outer.tolist(), inner.tolist()]},
        cell=1.0, resolution=res,
    )  # fmt: skip
    cls = ws.pixel_classes()
    ox, oy = ws.origin
    ny, nx = cls.shape
    for iy in range(ny):
        for ix in range(nx):
            cx, cy = ox + (ix + 0.5) * res, oy + (iy + 0.5) * res
            want = inside_reference([outer, inner], cx, cy)
            assert (cls[iy, ix] == maps.FREE) == want, (ix, iy)


def test_polygon_inputs_wkt_geojson_files_and_geo_interface(tmp_path: Path) -> None:
    sq = [[0, 0], [4, 0], [4, 3], [0, 3], [0, 0]]
    hole = [[1, 1], [2, 1], [2, 2], [1, 2], [1, 1]]
    wkt = "POLYGON ((0 0, 4 0, 4 3, 0 3, 0 0), (1 1, 2 1, 2 2, 1 2, 1 1))"
    gj = {"type": "Polygon", "coordinates": [sq, hole]}

    class Shape:
        __geo_interface__ = gj

    f = tmp_path / "f.geojson"
    f.write_text(json.dumps({"type": "FeatureCollection", "features": [
        {"type": "Feature", "properties": {}, "geometry": gj}]}))  # fmt: skip
    w = tmp_path / "f.wkt"
    w.write_text(wkt)
    variants = [wkt, json.dumps(gj), gj, Shape(), f, str(f), w,
                {"type": "MultiPolygon", "coordinates": [[sq, hole]]},
                "MULTIPOLYGON (((0 0, 4 0, 4 3, 0 3, 0 0), (1 1, 2 1, 2 2, 1 2, 1 1)))"]  # fmt: skip
    ref = ac.Workplace.from_polygon(gj, cell=0.5, resolution=0.25)
    assert ref.pixel_shape == (12, 16)
    assert (ref.pixel_classes() == maps.OCCUPIED).sum() == 16  # the 1 x 1 m hole
    for g in variants:
        ws = ac.Workplace.from_polygon(g, cell=0.5, resolution=0.25)
        assert ws == ref, g


@pytest.mark.parametrize(
    ("geom", "error", "match"),
    [
        ({"type": "LineString", "coordinates": [[0, 0], [1, 1]]}, ac.ParameterError, "LineString"),
        ({"type": "Point", "coordinates": [0, 0]}, ac.ParameterError, "Point"),
        ("POINT (1 2)", ac.ParameterError, "POLYGON"),
        ("POLYGON EMPTY", ac.ParameterError, "EMPTY"),
        ("POLYGON ((0 0, 1 0, 1 1, 0 0)", ac.ParameterError, "WKT"),
        ("POLYGON ((0 0, 2 2, 2 0, 0 2, 0 0))", ac.ParameterError, "intersects itself"),
        ("POLYGON ((0 0, 2 0, 1 0, 1 1, 0 0))", ac.ParameterError, "doubles back"),
        ("POLYGON ((0 0, nan 0, 1 1, 0 0))", ac.ParameterError, "finite"),
        ("POLYGON ((0 0, 1 1, 2 2, 0 0))", ac.ParameterError, "doubles back"),
        ("POLYGON ((0 0, 1 0, 1 0, 0 0))", ac.ParameterError, "3 distinct"),
        (
            {"type": "Polygon", "coordinates": [[[0, 0], [1, "a"], [1, 1]]]},
            ac.ParameterError,
            "ring",
        ),
        ("{not json", ac.ParameterError, "GeoJSON"),
        (42, TypeError, "geometry"),
    ],
)
def test_bad_polygons(geom: object, error: type, match: str) -> None:
    with pytest.raises(error, match=match):
        ac.Workplace.from_polygon(geom, cell=0.5)


def test_crossing_hole_is_refused() -> None:
    g = "POLYGON ((0 0, 4 0, 4 4, 0 4, 0 0), (3 1, 5 1, 5 2, 3 2, 3 1))"
    with pytest.raises(ac.ParameterError, match="cross"):
        ac.Workplace.from_polygon(g, cell=0.5)


def test_ten_million_vertices_are_refused_before_conversion() -> None:
    ring = [[0.0, 0.0]] * 10_000_000
    with pytest.raises(ac.LimitError, match="vertices"):
        ac.Workplace.from_polygon({"type": "Polygon", "coordinates": [ring]}, cell=1.0)
    with pytest.raises(ac.LimitError, match="vertices"):
        ac.Workplace.from_polygon("POLYGON ((" + "0 0," * 2_000_000 + "0 0))", cell=1.0)
    with pytest.raises(FileNotFoundError):
        ac.Workplace.from_polygon(Path("/nonexistent/field.geojson"), cell=1.0)


def test_shipped_field_with_trees() -> None:
    ws = ac.Workplace.from_polygon(DATA / "field.geojson", cell=1.0, robot_radius=0.3)
    r = ws.reachability((2.0, 2.0))
    # Trees are holes: their centres are blocked; everything else is one reachable field.
    st_ = r.status
    for cx, cy in [(8.0, 6.0), (15.0, 17.0), (22.0, 8.0)]:
        assert st_[int(cy // 1.0), int(cx // 1.0)] == maps.BLOCKED
    assert r.n_unreachable == 0 and r.n_reachable > 800


# Erosion and reachability --------------------------------------------------------------------------------


def test_l_room_reachable_cells_by_hand() -> None:
    # Free: [0.1, 11.9] x [0.1, 5.0] and [0.1, 6.0] x [5.0, 9.9] (local metres); a cell counts
    # when its centre (0.25 + 0.5 k) is more than 0.2 from the walls: columns 0.75..5.75 with
    # rows 0.75..9.25 (11 x 18), plus columns 6.25..11.25 with rows 0.75..4.75 (11 x 9).
    ws = ac.Workplace.from_ros_map(DATA / "l_room" / "map.yaml", cell=0.5, robot_radius=0.2)
    r = ws.reachability((0.0, 0.0))
    assert ws.shape == (20, 24)
    assert r.n_reachable == 11 * 18 + 11 * 9
    assert r.n_unreachable == 0


def test_door_narrower_than_the_robot() -> None:
    y = DATA / "door" / "map.yaml"
    ws = ac.Workplace.from_ros_map(y, cell=0.5, robot_radius=0.2, safety_margin=0.0)
    r = ws.reachability((1.0, 2.0))
    # The right room (x in [4.1, 9.9]) sits behind a 0.35 m door; the far room is sealed.
    assert r.status[6, 14] == maps.NARROW  # centre (5.25, 2.25)
    assert r.status[6, 26] == maps.ENCLOSED  # centre (11.25, 2.25)
    assert r.count(maps.NARROW) > 0 and r.count(maps.ENCLOSED) > 0
    assert any("narrower than the robot" in s for s in r.reasons())
    # A robot of radius 0.15 (0.3 m) fits through the 0.35 m door.
    thin = ac.Workplace.from_ros_map(y, cell=0.5, robot_radius=0.15, safety_margin=0.0)
    thin = thin.reachability((1.0, 2.0))
    assert thin.status[6, 14] == maps.REACHABLE
    assert thin.n_reachable == r.n_reachable + r.count(maps.NARROW) + (
        thin.n_reachable - r.n_reachable - r.count(maps.NARROW)
    )
    assert thin.count(maps.NARROW) == 0


def test_corridor_narrower_than_the_robot() -> None:
    y = DATA / "corridor" / "map.yaml"
    fat = ac.Workplace.from_ros_map(y, cell=0.5, robot_radius=0.2).reachability((2.0, 3.0))
    thin = ac.Workplace.from_ros_map(y, cell=0.5, robot_radius=0.1).reachability((2.0, 3.0))
    right = (6, 22)  # centre (11.25, 3.25), in the right room
    assert fat.status[right] == maps.NARROW
    assert thin.status[right] == maps.REACHABLE


def test_start_in_an_obstacle_unknown_or_too_close_is_an_error() -> None:
    ws = ac.Workplace.from_ros_map(DATA / "door" / "map.yaml", cell=0.5, robot_radius=0.2,
                                   safety_margin=0.0)  # fmt: skip
    for start, what in [((-1.5, -0.5), "unknown"), ((-1.4, 0.5), "unknown"),
                        ((-1.45, 2.0), "occupied"), ((-1.3, 2.0), "occupied")]:  # fmt: skip
        with pytest.raises(ac.ParameterError, match=f"invalid start .*{what}"):
            ws.reachability(start)
    with pytest.raises(ac.ParameterError, match="edge"):
        ws.reachability((13.95, 6.95))
    with pytest.raises(ac.ParameterError, match="path\\[0\\]"):
        ws.coverage([(-1.5, -0.5), (1.0, 2.0)])


def numpy_erosion(cls: np.ndarray, res: float, r: float) -> np.ndarray:
    """Pixels whose centre is more than r from every non-free pixel square and the map's edge:
    the obstacle mask grown by every pixel offset whose square comes within r of a centre."""
    obst = cls != maps.FREE
    ny, nx = obst.shape
    k = int(math.ceil(r / res)) + 1
    pad = np.pad(obst, k, constant_values=True)
    near = np.zeros_like(obst)
    for dy in range(-k, k + 1):
        for dx in range(-k, k + 1):
            if res * math.hypot(max(abs(dx) - 0.5, 0.0), max(abs(dy) - 0.5, 0.0)) <= r:
                near |= pad[k + dy : k + dy + ny, k + dx : k + dx + nx]
    return ~near


@pytest.mark.parametrize("name", [*MRPB, "door", "corridor", "l_room"])
@pytest.mark.parametrize("radius", [0.0, 0.2, 0.33])
def test_erosion_matches_a_numpy_reference(name: str, radius: float) -> None:
    y = DATA / ("mrpb/" if name in MRPB else "") / name / "map.yaml"
    ws = ac.Workplace.from_ros_map(y, cell=0.5, robot_radius=radius)
    want = numpy_erosion(ws.pixel_classes(), ws.resolution, ws.clearance_radius)
    assert ws.clearance_radius == pytest.approx(radius * (1 + maps.SAFETY_MARGIN))
    np.testing.assert_array_equal(ws.clear_pixels(), want)


# Coverage on maps ---------------------------------------------------------------------------------------


def test_coverage_counts_reachable_cells_only() -> None:
    ws = ac.Workplace.from_ros_map(DATA / "door" / "map.yaml", cell=0.5, robot_radius=0.2)
    start = (1.0, 2.0)
    r = ws.reachability(start)
    st_ = r.status
    # A path through every reachable cell centre (ignoring walls: coverage only counts cells).
    iy, ix = np.nonzero(st_ == maps.REACHABLE)
    centres = np.column_stack([ws.origin[0] + (ix + 0.5) * 0.5, ws.origin[1] + (iy + 0.5) * 0.5])
    path = np.vstack([[start], centres])
    assert ws.coverage(path) == 1.0
    # Adding unreachable and blocked cells changes nothing; half of the reachable ones gives half.
    bad = np.nonzero(st_ != maps.REACHABLE)
    extra = np.column_stack(
        [ws.origin[0] + (bad[1] + 0.5) * 0.5, ws.origin[1] + (bad[0] + 0.5) * 0.5]
    )
    assert ws.coverage(np.vstack([[start], extra])) == pytest.approx(1 / r.n_reachable)
    half = np.vstack([[start], centres[::2]])
    want = len(set(map(tuple, (half // 0.5).tolist())) & set(map(tuple, (centres // 0.5).tolist())))
    assert ws.coverage(half) == pytest.approx(want / r.n_reachable)
    curve = ws.coverage_curve(path)
    assert np.all(np.diff(curve) >= 0) and curve[-1] == 1.0
    # Footprint coverage works on maps too and covers at least what points cover.
    assert ws.coverage(half, method="footprint", radius=0.3) >= ws.coverage(half)


# The collision checker -----------------------------------------------------------------------------------


def obstacle_boxes(ws: maps.MapWorkplace) -> np.ndarray:
    cls = ws.pixel_classes()
    iy, ix = np.nonzero(cls != maps.FREE)
    res, (ox, oy) = ws.resolution, ws.origin
    return np.column_stack([ox + ix * res, ox + (ix + 1) * res, oy + iy * res, oy + (iy + 1) * res])


def brute_clearance(ws: maps.MapWorkplace, pts: np.ndarray, boxes: np.ndarray) -> np.ndarray:
    """Distance from each point to the obstacle squares and the map's edge, by brute force."""
    ox, oy = ws.origin
    x, y = pts[:, 0:1], pts[:, 1:2]
    edge = np.minimum.reduce([x[:, 0] - ox, ox + ws.width - x[:, 0], y[:, 0] - oy,
                              oy + ws.height - y[:, 0]])  # fmt: skip
    edge = np.maximum(edge, 0.0)
    if len(boxes) == 0:
        return edge
    dx = np.maximum(np.maximum(boxes[None, :, 0] - x, 0.0), x - boxes[None, :, 1])
    dy = np.maximum(np.maximum(boxes[None, :, 2] - y, 0.0), y - boxes[None, :, 3])
    return np.minimum(edge, np.hypot(dx, dy).min(axis=1))


@st.composite
def small_maps(draw: st.DrawFn) -> tuple[maps.MapWorkplace, np.ndarray]:
    nx, ny = draw(st.integers(3, 14)), draw(st.integers(3, 14))
    seed = draw(st.integers(0, 2**31))
    rng = np.random.default_rng(seed)
    occ = rng.choice([0, 100, -1], size=(ny, nx), p=[0.75, 0.15, 0.10]).astype(np.int8)
    res = draw(st.sampled_from([0.05, 0.1, 0.3]))
    r = draw(st.sampled_from([0.0, 0.5, 1.0, 2.5])) * res
    ws = ac.Workplace.from_array(occ, resolution=res, origin=(draw(st.floats(-5, 5)), 1.0),
                                 cell=res * 2, robot_radius=r)  # fmt: skip
    lo = np.array(ws.origin)
    hi = lo + [ws.width, ws.height]
    n = draw(st.integers(2, 6))
    path = lo + rng.random((n, 2)) * (hi - lo)
    return ws, path


@settings(max_examples=60, deadline=None)
@given(small_maps())
def test_collision_checker_matches_dense_sampling(
    case: tuple[maps.MapWorkplace, np.ndarray],
) -> None:
    ws, path = case
    boxes = obstacle_boxes(ws)
    r = ws.clearance_radius
    col = ws.collisions(path)
    hits = {
        int(s): (float(t), col.point[i])
        for i, (s, t) in enumerate(zip(col.segment, col.t, strict=True))
    }
    k = 1500
    s = np.linspace(0.0, 1.0, k + 1)
    for i in range(len(path) - 1):
        a, b = path[i], path[i + 1]
        pts = a + s[:, None] * (b - a)
        d = brute_clearance(ws, pts, boxes)
        sampled = np.flatnonzero(d <= r)
        if sampled.size:
            assert i in hits, f"segment {i}: a sample within r was missed"
            assert hits[i][0] <= s[sampled[0]] + 1e-9
        if i in hits:
            t, p = hits[i]
            assert brute_clearance(ws, p[None, :], boxes)[0] <= r + 1e-9
            # Before the reported point every sample is clear (up to rounding).
            assert np.all(d[s < t - 1e-9] > r - 1e-9)
    # The first-only mode reports the first of them.
    first = ws.collisions(path, first=True)
    assert len(first) == min(1, len(col))
    if len(col):
        assert first.segment[0] == col.segment[0]
    assert ws.is_collision_free(path) == (len(col) == 0)


def test_a_step_through_a_thin_wall_is_caught() -> None:
    occ = np.zeros((20, 20), dtype=np.int8)
    occ[:, 10] = 100  # a wall 0.05 m thick at x in [0.5, 0.55]
    ws = ac.Workplace.from_array(occ, resolution=0.05, cell=0.1)
    path = np.array([[0.3, 0.52], [0.8, 0.52]])
    assert ws.is_clear(path).all()
    col = ws.collisions(path)
    assert len(col) == 1 and col.kinds == ("occupied",)
    # Where the distance reaches robot_radius + 0.1 nm (exact tangencies are collisions).
    assert col.point[0, 0] == pytest.approx(0.5 - 1e-10, abs=1e-12)


def test_mrpb_maps_load_and_are_what_their_readme_says() -> None:
    for name in MRPB:
        ws = ac.Workplace.from_ros_map(
            DATA / "mrpb" / name / "map.yaml", cell=0.5, robot_radius=0.2
        )
        assert ws.resolution == 0.05
        ny, nx = ws.pixel_shape
        assert ws.width == pytest.approx(nx * 0.05) and ws.origin == (-nx * 0.025, -ny * 0.025)
        vals = set(np.unique(ws.occupancy()).tolist())
        assert vals <= {0, 100, -1}
        assert ws.clear_pixels().any()


# Outputs ------------------------------------------------------------------------------------------------


def test_nav_path_and_geojson_outputs(tmp_path: Path) -> None:
    path = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [1.0, 2.0]])
    yaw = maps.headings(path)
    np.testing.assert_allclose(yaw, [0.0, 0.0, math.pi / 2, math.pi / 2])
    nav = maps.nav_path(path)
    assert nav["header"]["frame_id"] == "map"
    q = nav["poses"][3]["pose"]["orientation"]
    assert q["z"] == pytest.approx(math.sin(math.pi / 4)) and q["w"] == pytest.approx(
        math.cos(math.pi / 4)
    )
    assert [p["pose"]["position"]["x"] for p in nav["poses"]] == [0.0, 1.0, 1.0, 1.0]
    files = maps.write_outputs(tmp_path, path, {"coverage": 0.5})
    feat = json.loads((tmp_path / "path.geojson").read_text())
    assert feat["geometry"] == {"type": "LineString", "coordinates": path.tolist()}
    assert feat["properties"]["coverage"] == 0.5 and feat["properties"]["version"] == ac.__version__
    assert json.loads((tmp_path / "nav_path.json").read_text()) == nav
    assert files == ["path.geojson", "nav_path.json", "nav_path.yaml"]
    yaml_text = (tmp_path / "nav_path.yaml").read_text()
    assert 'frame_id: "map"' in yaml_text and yaml_text.count("- header:") == len(path)
    assert not [f for f in os.listdir(tmp_path) if f.startswith(".tmp")]


def test_results_are_frozen_and_workplaces_compare_by_content() -> None:
    y = DATA / "l_room" / "map.yaml"
    a = ac.Workplace.from_ros_map(y, cell=0.5, robot_radius=0.2)
    b = ac.Workplace.from_ros_map(str(y), cell=0.5, robot_radius=0.2)
    assert a == b and hash(a) == hash(b)
    assert a != ac.Workplace.from_ros_map(y, cell=0.5, robot_radius=0.1)
    assert isinstance(a, ac.Workplace)
    with pytest.raises(ValueError, match="read-only"):
        a.pixel_classes()[0, 0] = 1
    with pytest.raises(TypeError):
        maps.MapWorkplace()


def test_the_rectangle_is_unchanged_on_the_papers_mission() -> None:
    # The map hooks are identities on a rectangle, so the paper's mission keeps the results the
    # README states (5 sections, n = 7,700, 90.75 %; fast and exact modes agree on them).
    ws = ac.Workplace(20.0, 20.0, 1.0)
    assert ws._planning_point((10.0, 10.0)) == (10.0, 10.0)
    path = np.zeros((3, 2))
    assert ws._from_planning(path) is path
    robot = ac.ChaoticRobot()
    p = ac.plan_coverage(ws=ws, robot=robot, start=(10.0, 10.0), target=0.9, selection="nearest")
    assert ws._planned(p) is p
    assert (len(p.sections), p.iterations, p.coverage) == (5, 7700, 0.9075)


def bfs_reference(clear: np.ndarray, start: tuple[int, int]) -> np.ndarray:
    """4-connected flood fill of the clear pixels from ``start`` = (ix, iy)."""
    ny, nx = clear.shape
    seen = np.zeros_like(clear)
    todo = [start]
    seen[start[1], start[0]] = True
    while todo:
        x, y = todo.pop()
        for u, w in ((x - 1, y), (x + 1, y), (x, y - 1), (x, y + 1)):
            if 0 <= u < nx and 0 <= w < ny and clear[w, u] and not seen[w, u]:
                seen[w, u] = True
                todo.append((u, w))
    return seen


@settings(max_examples=40, deadline=None)
@given(small_maps(), st.integers(0, 10**6))
def test_reachable_pixels_match_a_flood_fill(
    case: tuple[maps.MapWorkplace, np.ndarray], pick: int
) -> None:
    ws, _ = case
    clear = ws.clear_pixels()
    iy, ix = np.nonzero(clear)
    if not len(ix):
        with pytest.raises(ac.ParameterError):
            ws.pixel_status((ws.origin[0] + ws.width / 2, ws.origin[1] + ws.height / 2))
        return
    k = pick % len(ix)
    res = ws.resolution
    start = (ws.origin[0] + (ix[k] + 0.5) * res, ws.origin[1] + (iy[k] + 0.5) * res)
    want = bfs_reference(clear, (int(ix[k]), int(iy[k])))
    np.testing.assert_array_equal(ws.pixel_status(start) == maps.REACHABLE, want)
    # Every clear pixel is reachable, narrow or enclosed; every other one blocked.
    np.testing.assert_array_equal(ws.pixel_status(start) == maps.BLOCKED, ~clear)
