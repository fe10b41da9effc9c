"""Writes the hand-made test maps of this folder (run from anywhere: python make_maps.py).

- l_room/: an L-shaped room, 12 x 10 m, as a ROS map with a grayscale PNG (0.05 m/pixel);
- corridor/: two rooms joined by a 0.3 m wide, 4 m long corridor (narrower than a robot of
  radius 0.2), as a ROS map with an ASCII PGM (P2, 0.1 m/pixel);
- door/: two rooms, the right one behind a door 0.35 m wide (narrower than 2 x 0.2 m), and a
  third room sealed off, as a ROS map with a binary PGM (P5, 0.05 m/pixel), unknown outside;
- field.geojson: a field boundary (40 x 25 m, one corner cut) with six round trees (holes).

Pixel values follow map_server's trinary convention: 254 free, 0 occupied, 205 unknown.
"""

from __future__ import annotations

import json
import math
import os
import struct
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))
FREE, OCC, UNK = 254, 0, 205

YAML = """image: {image}
resolution: {res}
origin: [{ox}, {oy}, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
"""


def grid(w: int, h: int, value: int) -> list[list[int]]:
    return [[value] * w for _ in range(h)]


def fill(img: list[list[int]], x0: int, y0: int, x1: int, y1: int, value: int) -> None:
    """Pixels x0 <= x < x1, y0 <= y < y1 in map rows (y up); img rows are top first."""
    h = len(img)
    for y in range(y0, y1):
        for x in range(x0, x1):
            img[h - 1 - y][x] = value


def write_png(path: str, img: list[list[int]]) -> None:
    raw = b"".join(b"\x00" + bytes(row) for row in img)

    def chunk(kind: bytes, data: bytes) -> bytes:
        return (
            struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
        )

    ihdr = struct.pack(">IIBBBBB", len(img[0]), len(img), 8, 0, 0, 0, 0)
    with open(path, "wb") as fh:
        fh.write(
            b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(raw, 9))
        )
        fh.write(chunk(b"IEND", b""))


def write_pgm(path: str, img: list[list[int]], ascii_: bool) -> None:
    h, w = len(img), len(img[0])
    with open(path, "wb") as fh:
        if ascii_:
            fh.write(f"P2\n# {os.path.basename(path)}\n{w} {h}\n255\n".encode())
            for row in img:
                fh.write((" ".join(map(str, row)) + "\n").encode())
        else:
            fh.write(f"P5\n{w} {h}\n255\n".encode())
            fh.write(b"".join(bytes(row) for row in img))


def write_map(name: str, img: list[list[int]], ext: str, res: float, origin: tuple[float, float],
              ascii_: bool = False) -> None:  # fmt: skip
    folder = os.path.join(HERE, name)
    os.makedirs(folder, exist_ok=True)
    image = f"map.{ext}"
    if ext == "png":
        write_png(os.path.join(folder, image), img)
    else:
        write_pgm(os.path.join(folder, image), img, ascii_)
    with open(os.path.join(folder, "map.yaml"), "w") as fh:
        fh.write(YAML.format(image=image, res=res, ox=origin[0], oy=origin[1]))


def l_room() -> None:
    # 12 x 10 m at 0.05 m: walls 0.1 m thick; the L is the room minus its top-right 6 x 5 m.
    w, h = 240, 200
    img = grid(w, h, OCC)
    fill(img, 2, 2, w - 2, 100, FREE)
    fill(img, 2, 100, 120, h - 2, FREE)
    write_map("l_room", img, "png", 0.05, (-1.0, -2.0))


def corridor() -> None:
    # 14 x 6 m at 0.1 m: rooms 5 x 5 m each side, corridor 3 pixels (0.3 m) wide, 4 m long.
    w, h = 140, 60
    img = grid(w, h, OCC)
    fill(img, 1, 1, 51, 59, FREE)
    fill(img, 89, 1, 139, 59, FREE)
    fill(img, 51, 29, 89, 32, FREE)
    write_map("corridor", img, "pgm", 0.1, (0.0, 0.0), ascii_=True)


def door() -> None:
    # 16 x 8 m at 0.05 m, unknown outside a 15 x 7 m building; wall at x = 6 m with a door of
    # 7 pixels (0.35 m); a sealed room at the far right.
    w, h = 320, 160
    img = grid(w, h, UNK)
    fill(img, 10, 10, 310, 150, OCC)
    fill(img, 12, 12, 118, 148, FREE)
    fill(img, 122, 12, 238, 148, FREE)
    fill(img, 118, 76, 122, 83, FREE)
    fill(img, 242, 12, 308, 148, FREE)
    write_map("door", img, "pgm", 0.05, (-2.0, -1.0))


def field() -> None:
    outer = [[0.0, 0.0], [40.0, 0.0], [40.0, 18.0], [33.0, 25.0], [0.0, 25.0], [0.0, 0.0]]
    trees = [(8.0, 6.0, 1.0), (15.0, 17.0, 1.5), (22.0, 8.0, 0.8), (28.0, 15.0, 1.2),
             (34.0, 6.0, 1.0), (6.0, 19.0, 0.7)]  # fmt: skip
    holes = []
    for cx, cy, r in trees:
        ring = [[round(cx + r * math.cos(2 * math.pi * k / 16), 6),
                 round(cy + r * math.sin(2 * math.pi * k / 16), 6)] for k in range(16)]  # fmt: skip
        holes.append(ring + [ring[0]])
    feature = {
        "type": "Feature",
        "properties": {"name": "field with six trees", "units": "m"},
        "geometry": {"type": "Polygon", "coordinates": [outer, *holes]},
    }
    with open(os.path.join(HERE, "field.geojson"), "w") as fh:
        json.dump(feature, fh, indent=1)
        fh.write("\n")


if __name__ == "__main__":
    l_room()
    corridor()
    door()
    field()
