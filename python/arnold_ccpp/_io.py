"""Atomic file output: write to a temporary file in the same folder, then rename over the target."""

from __future__ import annotations

import contextlib
import csv
import json
import math
import os
import tempfile
from collections.abc import Callable, Iterator, Mapping
from typing import IO, Any

import numpy as np


@contextlib.contextmanager
def atomic_write(path: str | os.PathLike[str], *, binary: bool = False) -> Iterator[IO[Any]]:
    """Yields a file handle; on success the file replaces ``path`` in one rename, on failure the
    temporary file is removed and ``path`` is untouched."""
    path = os.fspath(path)
    folder = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(prefix=".tmp-", suffix=os.path.basename(path), dir=folder)
    # mkstemp makes the file private (0600); give it the permissions open() would.
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)
    try:
        fh: IO[Any] = os.fdopen(fd, "wb") if binary else os.fdopen(fd, "w", newline="")
        with fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def plain(value: Any, leaf: Callable[[Any], object] | None = None) -> Any:
    """``value`` as plain Python data: mappings as dicts with string keys, lists and tuples as
    lists, NumPy arrays as (nested) lists and NumPy scalars as Python numbers. ``leaf`` is called
    on every other value (it may raise to refuse one)."""
    if isinstance(value, Mapping):
        return {str(k): plain(x, leaf) for k, x in value.items()}
    if isinstance(value, list | tuple):
        return [plain(x, leaf) for x in value]
    if isinstance(value, np.ndarray):
        return plain(value.tolist(), leaf)
    if isinstance(value, np.generic):
        return value.item()
    if leaf is not None:
        leaf(value)
    return value


def json_safe(data: Any) -> Any:
    """``data`` with every non-finite float written as the string ``"inf"``, ``"-inf"`` or
    ``"nan"`` (strict JSON has no such numbers; e.g. ``max_scale = inf``, no limit)."""
    if isinstance(data, float) and not math.isfinite(data):
        return str(data)
    if isinstance(data, dict):
        return {k: json_safe(x) for k, x in data.items()}
    if isinstance(data, list | tuple):
        return [json_safe(x) for x in data]
    return data


def write_json(path: str | os.PathLike[str], data: Any) -> None:
    """Writes ``data`` as strict JSON (see :func:`json_safe`), atomically."""
    with atomic_write(path) as fh:
        json.dump(json_safe(data), fh, indent=2, sort_keys=False, allow_nan=False)
        fh.write("\n")


#: First line of every path.csv: what the columns mean (units and frame).
PATH_CSV_NOTE = (
    "# arnold-ccpp path; frame: the workplace with its origin at the lower-left corner; x to the "
    "right and y up; x y and arc_length in the units of the workplace's width/height/cell; "
    "heading in radians counter-clockwise from +x (direction of travel to the next point)"
)


def path_columns(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Arc length from the first point and heading (direction of travel, radians in (-pi, pi],
    counter-clockwise from +x) at each row of a ``(n, 2)`` path. A row takes the direction of the
    segment leaving it; the last row and rows where the path pauses (zero-length segments) keep
    the previous direction, rows before the first move take the first (0 for a path that never
    moves)."""
    pts = np.asarray(points, dtype=np.float64)
    d = np.diff(pts, axis=0)
    seg = np.hypot(d[:, 0], d[:, 1])
    arc = np.concatenate([[0.0], np.cumsum(seg)])
    heading = np.zeros(len(pts))
    moving = seg > 0
    if moving.any():
        ang = np.arctan2(d[:, 1], d[:, 0])
        # the last moving segment at or before each row (the first one before any move)
        idx = np.maximum.accumulate(np.where(moving, np.arange(len(seg)), 0))
        idx[: int(np.argmax(moving))] = int(np.argmax(moving))
        heading[:-1] = ang[idx]
        heading[-1] = ang[idx[-1]]
    return arc, heading


def write_path_csv(
    path: str | os.PathLike[str],
    points: np.ndarray,
    *,
    extra: dict[str, np.ndarray] | None = None,
) -> None:
    """A path as CSV: a ``#`` line stating units and frame (:data:`PATH_CSV_NOTE`), then the
    header ``index,<extra columns>,x,y,arc_length,heading`` and one row per point, full float
    precision (repr round-trips). ``extra`` maps column names to integer arrays with one entry per
    point (e.g. the plan's section index). Read it with ``numpy.genfromtxt(p, delimiter=",",
    names=True, skip_header=1)`` or ``pandas.read_csv(p, comment="#")``."""
    pts = np.asarray(points, dtype=np.float64)
    arc, heading = path_columns(pts)
    cols = dict(extra or {})
    for name, col in cols.items():
        if len(col) != len(pts):
            raise ValueError(f"column {name!r} has {len(col)} entries for {len(pts)} points")
    with atomic_write(path) as fh:
        fh.write(PATH_CSV_NOTE + "\n")
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(["index", *cols, "x", "y", "arc_length", "heading"])
        columns = [c.tolist() for c in cols.values()]
        for i in range(len(pts)):
            w.writerow(
                [i, *(c[i] for c in columns), repr(float(pts[i, 0])), repr(float(pts[i, 1])),
                 repr(float(arc[i])), repr(float(heading[i]))]
            )  # fmt: skip


def read_path_csv(path: str | os.PathLike[str]) -> np.ndarray:
    """The ``x, y`` columns of a path CSV as float64 ``(n, 2)``: the files :func:`write_path_csv`
    writes (``#`` lines, then a header naming the columns) and plain ``x,y`` files alike. Raises
    ValueError naming the file when there is no ``x`` and ``y`` header or a row is not numbers."""
    with open(path, encoding="utf-8", newline="") as fh:
        rows = [r for r in csv.reader(fh) if r and not r[0].lstrip().startswith("#")]
    header = [c.strip() for c in rows[0]] if rows else []
    if "x" not in header or "y" not in header:
        raise ValueError(f"invalid path file {os.fspath(path)!r}: expected a header with x and y")
    ix, iy = header.index("x"), header.index("y")
    try:
        pts = np.array([[float(r[ix]), float(r[iy])] for r in rows[1:]], dtype=np.float64)
    except (ValueError, IndexError):
        raise ValueError(
            f"invalid path file {os.fspath(path)!r}: the x and y of every row must be numbers"
        ) from None
    return pts.reshape(-1, 2)


def run_info(argv: list[str]) -> dict[str, Any]:
    """What made a report: the command line, a UTC timestamp and the versions of Python, NumPy
    and the package (with the platform)."""
    import datetime
    import platform
    import shlex

    from ._version import __version__

    return {
        "command_line": shlex.join(["arnold-ccpp", *argv]),
        "created_utc": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        "arnold_ccpp": __version__,
        "python": platform.python_version(),
        "numpy": np.__version__,
        "platform": platform.platform(),
    }


#: A folder holding this file was written by arnold-ccpp: the file lists what it wrote there, so
#: a rerun may refresh the folder without ``--force`` when nothing else is in it. While a run is
#: writing (``"complete": false``) every file in the folder is the run's: the folder held only
#: arnold-ccpp's files when the run began, so a run stopped half-way can be rerun too.
MARKER = ".arnold-ccpp.json"


def written_files(folder: str) -> list[str]:
    """Files under ``folder`` (relative paths, sorted), the marker and the atomic writer's
    temporary files excluded."""
    out = []
    for root, _dirs, files in os.walk(folder):
        for f in files:
            rel = os.path.relpath(os.path.join(root, f), folder)
            # .tmp-* are the atomic writer's own, left only by a run killed with SIGKILL
            if rel != MARKER and not f.startswith(".tmp-"):
                out.append(rel.replace(os.sep, "/"))
    return sorted(out)


def refreshable(folder: str) -> bool:
    """Whether ``folder`` holds only files that arnold-ccpp wrote there (see :data:`MARKER`)."""
    try:
        with open(os.path.join(folder, MARKER)) as fh:
            marker = json.load(fh)
        if marker.get("complete") is False:
            return True
        listed = set(marker["files"])
    except (OSError, ValueError, AttributeError, KeyError, TypeError):
        return False
    return set(written_files(folder)) <= listed


def write_marker(folder: str, command: str, *, complete: bool) -> None:
    """Records every file now under ``folder`` as written by ``command``; ``complete=False``
    while the run is still writing."""
    write_json(
        os.path.join(folder, MARKER),
        {
            "written_by": "arnold-ccpp",
            "command": command,
            "complete": complete,
            "files": written_files(folder),
        },
    )
