"""A fleet's files: one timed ``path_<i>.csv`` per robot, a picture of the regions and paths, an
animation of the fleet moving (GIF; matplotlib's ``FuncAnimation`` with the Pillow writer, the
``[plot]`` extra) and a ROS 2 bag (MCAP, written and read with ``rosbags``, the ``[ros]`` extra)
holding each robot's ``nav_msgs/msg/Path`` and its timed ``geometry_msgs/msg/PoseStamped`` stream.
Every file is written atomically (a temporary file or folder, then a rename)."""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
from typing import Any

import numpy as np

from .. import _io
from ..errors import ParameterError
from ..metrics import bounds
from . import spacing
from .fleet import FleetResult

#: The ROS 2 distribution whose message definitions the bag uses.
ROS_DISTRO = "ros2_humble"
#: Frames of the animation and its frame rate.
ANIMATION_FRAMES = 60
ANIMATION_FPS = 8


def write_paths(folder: str, result: FleetResult) -> list[str]:
    """``path_<i>.csv`` for every robot (columns ``index, time, x, y, arc_length, heading``):
    the file names."""
    names = []
    for i, (p, t) in enumerate(zip(result.paths, result.times, strict=True)):
        name = f"path_{i}.csv"
        _io.write_path_csv(os.path.join(folder, name), p, extra={"time": np.asarray(t)})
        names.append(name)
    return names


def figure(ws: Any, result: FleetResult) -> Any:
    """The regions (one colour each) with every robot's path and start on top."""
    from matplotlib.figure import Figure

    lo, hi = bounds(ws)
    fig = Figure(figsize=(7.0, 7.0 * (hi[1] - lo[1]) / max(hi[0] - lo[0], 1e-9) + 0.6))
    ax = fig.subplots()
    reg = np.where(result.regions >= 0, result.regions, np.nan).astype(float)
    ax.imshow(reg, origin="lower", cmap="tab10", vmin=0, vmax=9, alpha=0.35, interpolation="nearest",
              extent=(lo[0], hi[0], lo[1], hi[1]))  # fmt: skip
    if hasattr(ws, "occupancy"):
        occ = np.asarray(ws.pixel_classes()) != 0
        ax.imshow(np.where(occ, 1.0, np.nan), origin="lower", cmap="Greys", vmin=0, vmax=1,
                  extent=(lo[0], hi[0], lo[1], hi[1]), interpolation="nearest")  # fmt: skip
    cmap = _colours(result.k)
    for i, p in enumerate(result.paths):
        ax.plot(p[:, 0], p[:, 1], lw=0.5, color=cmap[i], label=f"robot {i}")
        ax.plot(*result.starts[i], marker="o", color=cmap[i], mec="k")
    ax.set_title(f"{result.k} robots, split {result.split}, makespan {result.makespan:.1f}")
    ax.set_aspect("equal")
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.legend(loc="upper right", fontsize=7)
    fig.tight_layout()
    return fig


def _colours(k: int) -> list[Any]:
    from matplotlib import colormaps

    cm = colormaps["tab10"]
    return [cm(i % 10) for i in range(k)]


def write_picture(path: str, ws: Any, result: FleetResult) -> None:
    with _io.atomic_write(path, binary=True) as fh:
        figure(ws, result).savefig(fh, format="png", dpi=90)


def write_animation(path: str, ws: Any, result: FleetResult, *, frames: int = ANIMATION_FRAMES,
                    fps: int = ANIMATION_FPS) -> None:  # fmt: skip
    """A GIF of the fleet moving: each robot a disc of its body (half the spacing) with its
    trail, ``frames`` frames evenly over the makespan."""
    from matplotlib.animation import FuncAnimation, PillowWriter
    from matplotlib.patches import Circle

    # The temporary first: a folder that cannot be written fails before any drawing.
    folder = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(prefix=".tmp-", suffix=".gif", dir=folder)
    os.close(fd)
    try:
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # the permissions open() would give (mkstemp's are 0600)
        fig = figure(ws, result)
        ax = fig.axes[0]
        for line in list(ax.lines):
            line.set_alpha(0.15)
        cols = _colours(result.k)
        timed = result.timed()
        discs = [ax.add_patch(Circle(tuple(t.points[0]), result.spacing / 2, color=cols[i],
                                     ec="k"))
                 for i, t in enumerate(timed)]  # fmt: skip
        trails = [ax.plot([], [], lw=1.0, color=cols[i])[0] for i in range(result.k)]
        ts = np.linspace(0.0, result.makespan, frames)
        title = ax.set_title("")

        def draw(j: int) -> list[Any]:
            for i, t in enumerate(timed):
                now = spacing.at(t, ts[j : j + 1])[0]
                discs[i].center = (float(now[0]), float(now[1]))
                past = t.points[t.times <= ts[j]]
                trails[i].set_data(past[:, 0], past[:, 1])
            title.set_text(f"t = {ts[j]:.1f}")
            return [*discs, *trails, title]

        anim = FuncAnimation(fig, draw, frames=frames, blit=False)
        anim.save(tmp, writer=PillowWriter(fps=fps), dpi=50)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def _typestore() -> Any:
    try:
        from rosbags.typesys import Stores, get_typestore
    except ImportError as exc:  # pragma: no cover - the [ros] extra
        raise ImportError("the ROS 2 bag needs rosbags: pip install 'arnold-ccpp[ros]'") from exc
    return get_typestore(Stores(ROS_DISTRO))


def _pose(ts: Any, x: float, y: float, heading: float, t: float, frame: str) -> Any:
    m = ts.types
    sec = int(np.floor(t))
    stamp = m["builtin_interfaces/msg/Time"](sec=sec, nanosec=int(round((t - sec) * 1e9)) % 10**9)
    header = m["std_msgs/msg/Header"](stamp=stamp, frame_id=frame)
    pos = m["geometry_msgs/msg/Point"](x=float(x), y=float(y), z=0.0)
    q = m["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=float(np.sin(heading / 2)),
                                          w=float(np.cos(heading / 2)))  # fmt: skip
    return m["geometry_msgs/msg/PoseStamped"](header=header,
                                              pose=m["geometry_msgs/msg/Pose"](position=pos, orientation=q))  # fmt: skip


def write_bag(folder: str, result: FleetResult, *, frame: str = "map") -> None:
    """A ROS 2 bag (MCAP) at ``folder`` (a bag is a folder: ``metadata.yaml`` and the ``.mcap``
    file): per robot ``i`` the topic ``/robot_<i>/plan`` (one ``nav_msgs/msg/Path`` at time 0)
    and ``/robot_<i>/pose`` (a ``geometry_msgs/msg/PoseStamped`` at each point's time). Written
    into a temporary folder beside it, then renamed into place."""
    from rosbags.rosbag2 import StoragePlugin, Writer

    store = _typestore()
    parent = os.path.dirname(os.path.abspath(folder))
    box = tempfile.mkdtemp(prefix=".tmp-bag-", dir=parent)
    # The writer makes the folder and names its .mcap file after it.
    tmp = os.path.join(box, os.path.basename(os.path.abspath(folder)))
    try:
        with Writer(tmp, version=9, storage_plugin=StoragePlugin.MCAP) as w:
            for i, (p, t) in enumerate(zip(result.paths, result.times, strict=True)):
                _, heading = _io.path_columns(p)
                poses = [_pose(store, p[j, 0], p[j, 1], heading[j], float(t[j]), frame)
                         for j in range(len(p))]  # fmt: skip
                path_t = "nav_msgs/msg/Path"
                c_path = w.add_connection(f"/robot_{i}/plan", path_t, typestore=store)
                header = store.types["std_msgs/msg/Header"](
                    stamp=store.types["builtin_interfaces/msg/Time"](sec=0, nanosec=0),
                    frame_id=frame)  # fmt: skip
                msg = store.types[path_t](header=header, poses=poses)
                w.write(c_path, 0, store.serialize_cdr(msg, path_t))
                pose_t = "geometry_msgs/msg/PoseStamped"
                c_pose = w.add_connection(f"/robot_{i}/pose", pose_t, typestore=store)
                for j, ps in enumerate(poses):
                    w.write(c_pose, int(round(float(t[j]) * 1e9)), store.serialize_cdr(ps, pose_t))
        old = None
        if os.path.exists(folder):
            old = tempfile.mkdtemp(prefix=".old-bag-", dir=parent)
            os.rmdir(old)
            os.replace(folder, old)
        os.replace(tmp, folder)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
    finally:
        shutil.rmtree(box, ignore_errors=True)


def read_bag(folder: str) -> dict[str, list[tuple[int, Any]]]:
    """The messages of a bag by topic, each ``(timestamp_ns, message)`` in time order (read with
    ``rosbags``)."""
    from rosbags.rosbag2 import Reader

    if not os.path.isdir(folder):
        raise ParameterError(f"invalid bag = {folder!r}: not a folder")
    store = _typestore()
    out: dict[str, list[tuple[int, Any]]] = {}
    with Reader(folder) as r:
        for conn, stamp, raw in r.messages():
            out.setdefault(conn.topic, []).append((stamp, store.deserialize_cdr(raw, conn.msgtype)))
    return out
