"""Fleets: k robots, each with its own keyed chaotic plan, that together cover or patrol one
workplace, share the work evenly and keep apart (docs/fleets.md).

- :mod:`.grid` — the reachable cells, geodesic distances, connected pieces;
- :mod:`.split` — the regions: DARP and balanced geodesic k-means, with contiguity repair;
- :mod:`.balance` — the regions evened, then balanced by the robots' measured times;
- :mod:`.spacing` — timed paths and the rule that keeps robots apart;
- :mod:`.fleet` — :class:`Fleet`, :class:`FleetPlan`, :class:`FleetPatrol`;
- :mod:`.measures` — makespan, balance, union coverage, overlap, fleet-wide idleness;
- :mod:`.sweep` — the boustrophedon of one region (a baseline);
- :mod:`.outputs` — timed CSVs, the picture, the animation and the ROS 2 bag.
"""

from .fleet import Fleet, FleetPatrol, FleetPlan, RegionPlanner, robot_key
from .fleet import dock as dock_row
from .spacing import SpacingError

__all__ = [
    "Fleet",
    "FleetPatrol",
    "FleetPlan",
    "RegionPlanner",
    "SpacingError",
    "dock_row",
    "robot_key",
]
