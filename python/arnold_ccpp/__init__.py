"""arnold-ccpp: unpredictable yet complete coverage paths for mobile robots.

The chaotic planner of Li, Fang, Wang, Xia and Song (FITEE 2019): an Arnold-flow chaotic robot,
the Map of its trajectories into the workplace, candidate sets (Algorithm 1), the contraction
transformation that links trajectories into one continuous path, the complete-coverage planner and
the mirror-mapping baseline, with a Rust core. The README states the conventions chosen where
the paper is silent or wrong.

>>> import arnold_ccpp as ac
>>> robot = ac.ChaoticRobot()
>>> ws = ac.Workplace(20.0, 20.0, 1.0)
>>> path = robot.trajectory(start=(1.0, 1.0), n=800)
>>> 0.0 <= ws.coverage(ws.compress(path)) <= 1.0
True
"""

from . import drive, keys, surveillance
from ._version import __version__
from .analysis import CoverageCurve, coverage_vs_iterations, lyapunov_exponents, sensitivity
from .baselines import boustrophedon, random_walk
from .candidates import (
    GREEDY_HEADINGS,
    GREEDY_HORIZONS,
    PAPER_HORIZONS,
    PAPER_THRESHOLD,
    CandidateSet,
    build_candidates,
    concat_candidates,
    greedy_candidates,
    start_grid,
)
from .compare import Comparison, compare_planners
from .defaults import auto_candidates
from .drive import DiffDrive
from .errors import (
    ArnoldError,
    EmptyCandidatesError,
    LimitError,
    NonFiniteError,
    ParameterError,
)
from .fleet import Fleet, FleetPatrol, FleetPlan
from .flows import Chen, Chua, Lorenz, Lu, Rossler, Sprott, UserFlow
from .keys import fingerprint, new_key
from .maps import Collisions, MapWorkplace, Reachability
from .metrics import Metrics, measure
from .mirror import MirrorRun, mirror_mapping
from .patrol import Patrol, PatrolOptions, patrol
from .planner import Plan, Section
from .planners import Greedy, Mirror, Nearest, Planner, RandomWalk, Sweep, plan_coverage
from .robot import Arnold, ChaoticRobot
from .study import Study, read_results
from .workplace import Contraction, Workplace

__all__ = [
    "Fleet",
    "FleetPatrol",
    "FleetPlan",
    "GREEDY_HEADINGS",
    "GREEDY_HORIZONS",
    "PAPER_HORIZONS",
    "PAPER_THRESHOLD",
    "Arnold",
    "ArnoldError",
    "Greedy",
    "Mirror",
    "Nearest",
    "Planner",
    "RandomWalk",
    "Sweep",
    "CandidateSet",
    "Chen",
    "Chua",
    "Collisions",
    "Comparison",
    "ChaoticRobot",
    "Contraction",
    "CoverageCurve",
    "DiffDrive",
    "EmptyCandidatesError",
    "LimitError",
    "Lorenz",
    "Lu",
    "MapWorkplace",
    "Metrics",
    "MirrorRun",
    "NonFiniteError",
    "ParameterError",
    "Patrol",
    "Plan",
    "Reachability",
    "Rossler",
    "Section",
    "Sprott",
    "Study",
    "UserFlow",
    "Workplace",
    "__version__",
    "auto_candidates",
    "boustrophedon",
    "build_candidates",
    "compare_planners",
    "concat_candidates",
    "coverage_vs_iterations",
    "drive",
    "fingerprint",
    "new_key",
    "greedy_candidates",
    "keys",
    "lyapunov_exponents",
    "measure",
    "mirror_mapping",
    "patrol",
    "PatrolOptions",
    "plan_coverage",
    "random_walk",
    "read_results",
    "sensitivity",
    "start_grid",
    "surveillance",
]

from ._annotations import resolve as _resolve_annotations

_resolve_annotations(globals()[name] for name in __all__)
del _resolve_annotations
