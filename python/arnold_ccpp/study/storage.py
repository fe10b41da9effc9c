"""A study's results on disk: one Parquet file per finished task in a hive-partitioned dataset,
``planner=<name>/workplace=<label>/<task id>.parquet``.

Each file is written to a temporary file in its folder (a name starting with ``.``, which Parquet
readers skip) and renamed over its final name in one ``os.replace``, so a file either exists
whole or not at all: a killed or interrupted study leaves no partial file, and a rerun skips the
tasks whose file exists. Partition values are percent-encoded in the folder names (``mirror
(position)`` is ``mirror%20%28position%29``); readers decode them.
"""

from __future__ import annotations

import functools
import os
from collections.abc import Iterable, Mapping
from typing import Any
from urllib.parse import quote

from .._io import atomic_write
from .tasks import METRICS, OPTIONAL_METRICS, finite_or_none

#: Name of the file that marks a folder as a study's results (describes the study that wrote it).
MANIFEST = "_study.json"
#: Columns of every row, in order, with their Arrow types (the partition columns ``planner`` and
#: ``workplace`` come from the folder names).
COLUMNS: tuple[tuple[str, str], ...] = (
    ("task_id", "string"),
    ("workplace_digest", "string"),
    ("planner_params", "string"),
    ("start_index", "int64"),
    ("start_x", "float64"),
    ("start_y", "float64"),
    ("key_fingerprint", "string"),
    ("target", "float64"),
    ("version", "string"),
    ("status", "string"),
    ("reason", "string"),
    ("error", "string"),
    ("plan_coverage", "float64"),
    ("plan_iterations", "int64"),
    ("path_length", "float64"),
    ("n_points", "int64"),
    ("sections", "int64"),
    ("transits", "int64"),
    ("transit_length", "float64"),
    ("coverage", "float64"),
    ("reached", "bool_"),
    ("iterations", "int64"),
    ("length", "float64"),
    ("iterations_to_target", "int64"),
    ("length_to_target", "float64"),
    ("revisits", "float64"),
    ("evenness_cv", "float64"),
    ("transition_entropy", "float64"),
    ("hit_rate_velocity", "float64"),
    ("hit_rate_markov", "float64"),
    ("hit_rate", "float64"),
    ("spacing", "float64"),
    ("horizon", "float64"),
    ("turns", "int64"),
    ("turning", "float64"),
    ("collisions", "int64"),
    ("transit_share", "float64"),
    ("lyapunov", "float64"),
    ("seconds", "float64"),
    ("measure_seconds", "float64"),
    ("worker", "string"),
    ("traceback", "string"),
)
PARTITIONS = ("planner", "workplace")
assert {*METRICS, *OPTIONAL_METRICS} <= {c for c, _ in COLUMNS}


def require_pyarrow() -> Any:
    """The ``pyarrow`` module, or an ImportError naming the extra that installs it."""
    try:
        import pyarrow  # type: ignore[import-untyped,unused-ignore]
        import pyarrow.parquet  # type: ignore[import-untyped,unused-ignore]  # noqa: F401
    except ImportError:
        raise ImportError(
            "studies store their results with pyarrow, which is not installed: "
            "pip install 'arnold-ccpp[study]'"
        ) from None
    return pyarrow


@functools.cache
def schema() -> Any:
    """The Arrow schema of a stored row (without the partition columns)."""
    pa = require_pyarrow()
    return pa.schema([(name, getattr(pa, kind)()) for name, kind in COLUMNS])


def partition_dir(out: str | os.PathLike[str], planner: str, workplace: str) -> str:
    """The folder of a planner's and a workplace's rows."""
    return os.path.join(
        os.fspath(out),
        f"planner={quote(planner, safe='')}",
        f"workplace={quote(workplace, safe='')}",
    )


def row_path(out: str | os.PathLike[str], row: Mapping[str, Any]) -> str:
    """Where ``row`` is stored."""
    return os.path.join(
        partition_dir(out, row["planner"], row["workplace"]), f"{row['task_id']}.parquet"
    )


def write_row(out: str | os.PathLike[str], row: Mapping[str, Any]) -> str:
    """Writes ``row`` atomically as its own Parquet file; returns its path."""
    pa = require_pyarrow()
    import pyarrow.parquet as pq  # type: ignore[import-untyped,unused-ignore]

    names = [c for c, _ in COLUMNS]
    table = pa.Table.from_pylist([{c: finite_or_none(row.get(c)) for c in names}], schema=schema())
    path = row_path(out, row)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with atomic_write(path, binary=True) as fh:
        pq.write_table(table, fh, compression="zstd")
    return path


def finished(out: str | os.PathLike[str]) -> dict[str, str]:
    """The stored rows under ``out``: task id → file path (temporary files are not rows)."""
    found: dict[str, str] = {}
    root = os.fspath(out)
    if not os.path.isdir(root):
        return found
    for folder, dirs, files in os.walk(root):
        dirs[:] = [d for d in dirs if not d.startswith((".", "_"))]
        for f in files:
            if f.endswith(".parquet") and not f.startswith((".", "_")):
                found[f[: -len(".parquet")]] = os.path.join(folder, f)
    return found


def read_results(
    out: str | os.PathLike[str], *, as_: str = "pandas", task_ids: Iterable[str] | None = None
) -> Any:
    """The rows stored under ``out``, sorted by planner, workplace, start, key, target and task id.

    Parameters
    ----------
    out : path
        The folder a study ran into.
    as_ : {"pandas", "arrow"}
        A pandas ``DataFrame`` (default) or a ``pyarrow.Table``.
    task_ids : iterable of str, optional
        Keep only these tasks (a study's own, when several studies share a folder).

    Returns
    -------
    pandas.DataFrame or pyarrow.Table
        One row per finished task: the partition columns ``planner`` and ``workplace``, then the
        columns of :data:`COLUMNS`. Wall times and the worker are in
        :data:`~arnold_ccpp.study.tasks.WALL_COLUMNS`.
    """
    from .._validate import choice

    how = choice("as_", as_, ("pandas", "arrow"))
    pa = require_pyarrow()
    import pyarrow.dataset as ds  # type: ignore[import-untyped,unused-ignore]

    root = os.fspath(out)
    if not os.path.isdir(root):
        raise FileNotFoundError(f"no study results in {root!r}: not a folder")
    # Hive partitioning decodes the percent-encoded folder names.
    part = ds.HivePartitioning(
        pa.schema([(p, pa.string()) for p in PARTITIONS]), segment_encoding="uri"
    )
    files = sorted(finished(root).values())
    full = pa.schema([*((p, pa.string()) for p in PARTITIONS), *schema()])
    if files:
        dataset = ds.dataset(files, format="parquet", partitioning=part, partition_base_dir=root,
                             schema=full)  # fmt: skip
        table = dataset.to_table()
    else:
        table = full.empty_table()
    if task_ids is not None:
        import pyarrow.compute as pc  # type: ignore[import-untyped,unused-ignore]

        table = table.filter(pc.is_in(table["task_id"], value_set=pa.array(sorted(set(task_ids)))))
    table = table.select([*PARTITIONS, *(c for c, _ in COLUMNS)])
    table = table.sort_by(
        [
            (c, "ascending")
            for c in ("planner", "workplace", "start_index", "key_fingerprint", "target", "task_id")
        ]  # fmt: skip
    )
    if how == "arrow":
        return table
    try:
        import pandas  # type: ignore[import-untyped,unused-ignore]  # noqa: F401
    except ImportError:
        raise ImportError(
            "read_results returns a pandas DataFrame, and pandas is not installed: "
            "pip install 'arnold-ccpp[study]' (or pass as_='arrow')"
        ) from None
    return table.to_pandas().reset_index(drop=True)
