"""What the map checks return: the collision checker's :class:`Collisions`, a start's
:class:`Reachability`, their codes, and the limits and defaults of map workplaces."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

#: Default largest map, in pixels (4000 x 4000); raise it with ``max_pixels=``.
MAX_PIXELS = 16_000_000
#: Most polygon vertices accepted (all rings together).
MAX_VERTICES = 1_000_000
#: Largest GeoJSON or WKT text read (bytes), checked before parsing.
MAX_TEXT_BYTES = 64 * 1024 * 1024
#: Pixels a polygon is rasterised to at most when its resolution is chosen automatically.
AUTO_PIXELS = 4_000_000
#: The default safety margin, as a fraction of the robot radius: the plan keeps
#: ``robot_radius · (1 + SAFETY_MARGIN)`` from every obstacle, unknown pixel and the map's edge
#: (0.04 m for a 0.2 m robot), as Nav2 inflates its costmap beyond the robot's inscribed radius,
#: so a tracking error of a few millimetres does not touch a wall (docs/maps.md, "The safety
#: margin"). Less than a quarter, so that on cells of 2.5 radii (0.5 m for 0.2 m) a cell whose
#: centre is a half cell from a cell-aligned wall still counts.
SAFETY_MARGIN = 0.2

#: Codes of :meth:`MapWorkplace.cell_status`.
REACHABLE, NARROW, ENCLOSED, BLOCKED = 0, 1, 2, 3
CELL_STATUS = ("reachable", "narrow passage", "enclosed", "blocked")
#: Codes of :meth:`MapWorkplace.pixel_classes`.
FREE, OCCUPIED, UNKNOWN = 0, 1, 2
#: Codes of :attr:`Collisions.kind`.
COLLISION_KINDS = {1: "occupied", 2: "unknown", 3: "edge"}


@dataclass(frozen=True)
class Collisions:
    """Where a path leaves the free space of a map (see :meth:`MapWorkplace.collisions`).

    One row per segment that comes within the robot radius of an occupied or unknown pixel or of
    the map's edge: ``segment`` (int64 ``(k,)``; segment ``i`` joins path points ``i`` and
    ``i + 1``), ``t`` (float64 ``(k,)``, the fraction along the segment of its first unclear
    point), ``point`` (float64 ``(k, 2)``, that point, map frame, metres), ``kind`` (uint8
    ``(k,)``: 1 occupied, 2 unknown, 3 the map's edge), ``pixel`` (int64 ``(k, 2)``, the pixel
    ``(ix, iy)`` it comes too close to, row 0 at the bottom; ``-1`` for the edge).
    """

    segment: np.ndarray
    t: np.ndarray
    point: np.ndarray
    kind: np.ndarray
    pixel: np.ndarray
    robot_radius: float

    def __len__(self) -> int:
        return int(self.segment.shape[0])

    @property
    def kinds(self) -> tuple[str, ...]:
        """``kind`` as words: "occupied", "unknown" or "edge"."""
        return tuple(COLLISION_KINDS[int(k)] for k in self.kind)

    def to_json_dict(self, limit: int = 100) -> dict[str, Any]:
        """Count and the first ``limit`` collisions, JSON-ready."""
        n = min(len(self), limit)
        return {
            "count": len(self),
            "robot_radius": self.robot_radius,
            "first": [
                {
                    "segment": int(self.segment[i]),
                    "t": float(self.t[i]),
                    "point": [float(self.point[i, 0]), float(self.point[i, 1])],
                    "kind": COLLISION_KINDS[int(self.kind[i])],
                    "pixel": [int(self.pixel[i, 0]), int(self.pixel[i, 1])],
                }
                for i in range(n)
            ],
        }


@dataclass(frozen=True)
class Reachability:
    """The coverage cells of a map workplace for one start.

    ``status`` is uint8 ``(ny, nx)`` over the coverage grid (``status[iy, ix]``, row 0 at the
    bottom): 0 reachable (counted by coverage), 1 free but behind a passage narrower than the robot
    (``2 · robot_radius``), 2 free but walled off by obstacles or unknown space, 3 blocked (the
    cell's centre is within the robot radius of an obstacle, unknown space or the map's edge).
    """

    start: tuple[float, float]
    status: np.ndarray
    robot_radius: float

    def count(self, code: int) -> int:
        return int(np.count_nonzero(self.status == code))

    @property
    def n_reachable(self) -> int:
        """Reachable free cells: the denominator of coverage."""
        return self.count(REACHABLE)

    @property
    def n_unreachable(self) -> int:
        """Free cells the robot cannot reach from the start (narrow + enclosed)."""
        return self.count(NARROW) + self.count(ENCLOSED)

    def reasons(self) -> list[str]:
        """Sentences a user can read on what was left out and why."""
        out = []
        if self.count(NARROW):
            out.append(
                f"{self.count(NARROW)} free cells lie behind passages narrower than the robot "
                f"(2 x robot_radius = {2 * self.robot_radius:g} m)"
            )
        if self.count(ENCLOSED):
            out.append(
                f"{self.count(ENCLOSED)} free cells are walled off from the start by obstacles "
                "or unknown space"
            )
        return out

    def to_json_dict(self) -> dict[str, Any]:
        return {
            "start": list(self.start),
            "reachable_cells": self.n_reachable,
            "unreachable_cells": {
                "narrow_passage": self.count(NARROW),
                "enclosed": self.count(ENCLOSED),
            },
            "blocked_cells": self.count(BLOCKED),
            "reasons": self.reasons(),
        }
