"""``arnold-ccpp compare``: every planner on one mission, under the same metrics.

Planners: the greedy (coverage-aware) planner; the nearest-candidate planner on the paper's
candidate set (``plan_coverage``'s defaults: the paper's rule, sought in tiers that keep the end
off the walls, since the literal rule stalls there); mirror mapping in both modes; a random walk
at the robot's speed; a boustrophedon sweep. Each runs on
the mission (default: the paper's, 20 × 20, start (10, 10), target 90 %) and from ``n_random``
starts drawn uniformly in the workplace from a fixed seed; the table gives the mission's values
and the medians over the random starts, and checks the greedy planner's targets
(docs/conventions.md#comparison).

On a map workplace (docs/compare-on-maps.md) every planner avoids the obstacles; the mission
starts at the map's suggested start, the target is 99 % of the reachable free cells, the random
starts are clear pixel centres, and the report adds collisions, transit share and turns, the
map's targets (the greedy against the sweep) and map.png.

Layout: :mod:`.runner` (the runs and their rows, the targets), :mod:`.report` (Markdown, CSV,
JSON), :mod:`.figures` (coverage curves, paths) and :mod:`.cli` (the subcommand).
"""

from .cli import add_parser, check_flow_options, run_cli
from .report import COLUMNS, to_csv, to_markdown, write
from .runner import (
    BOUSTROPHEDON,
    GREEDY,
    HIT_RATE_BELOW_SWEEP,
    HIT_RATE_SLACK,
    MAP_HIT_RATE_RATIO,
    MAP_LENGTH_RATIO,
    MAP_TARGET,
    MAX_ITERATIONS,
    MAX_LENGTH,
    MIRROR_FOLD,
    MIRROR_POSITION,
    NEAREST,
    PLANNERS,
    RANDOM_WALK,
    Comparison,
    Run,
    compare,
    compare_planners,
    default_planners,
    map_starts,
)

__all__ = [
    "compare",
    "compare_planners",
    "default_planners",
    "BOUSTROPHEDON",
    "COLUMNS",
    "GREEDY",
    "HIT_RATE_BELOW_SWEEP",
    "HIT_RATE_SLACK",
    "MAP_HIT_RATE_RATIO",
    "MAP_LENGTH_RATIO",
    "MAP_TARGET",
    "MAX_ITERATIONS",
    "MAX_LENGTH",
    "MIRROR_FOLD",
    "MIRROR_POSITION",
    "NEAREST",
    "PLANNERS",
    "RANDOM_WALK",
    "Comparison",
    "Run",
    "add_parser",
    "compare",
    "map_starts",
    "check_flow_options",
    "run_cli",
    "to_csv",
    "to_markdown",
    "write",
]
