"""Type stubs of the private native module (checked with ``python -m mypy.stubtest``)."""

from collections.abc import Callable
from typing import Any, ClassVar, final

import numpy as np
import numpy.typing as npt

__all__ = [
    "CandidateSet",
    "FlowSpec",
    "GreedyOptions",
    "MapSpec",
    "Plan",
    "PlanOptions",
    "RobotSpec",
    "Section",
    "WorkplaceSpec",
    "build_candidates",
    "chaotic_drive_states",
    "compress",
    "contract",
    "coverage",
    "coverage_curve",
    "drive_track",
    "drive_trajectory",
    "lyapunov_exponents",
    "map_from_classes",
    "map_from_polygons",
    "map_from_ros",
    "map_reflect",
    "map_sweep",
    "mirror_mapping",
    "plan",
    "states",
    "trajectory",
    "visit_counts",
]

_F64 = npt.NDArray[np.float64]
_U8 = npt.NDArray[np.uint8]
_I64 = npt.NDArray[np.int64]
_Progress = Callable[[int, int], object] | None

@final
class FlowSpec:
    def __new__(
        cls,
        name: str,
        params: list[float],
        rhs: Callable[..., Any] | None = None,
        jacobian: Callable[..., Any] | None = None,
    ) -> FlowSpec: ...
    @property
    def name(self) -> str: ...
    @property
    def default_heading(self) -> str: ...
    @property
    def default_time_scale(self) -> float: ...
    @property
    def fixed_state(self) -> tuple[float, float, float]: ...
    def seed(self, start: tuple[float, float]) -> tuple[float, float, float]: ...
    def rhs(self, u: tuple[float, float, float]) -> tuple[float, float, float]: ...
    def jacobian(self, u: tuple[float, float, float]) -> list[list[float]]: ...

@final
class RobotSpec:
    def __new__(
        cls,
        flow: FlowSpec,
        time_scale: float,
        heading: str,
        speed: float,
        step: float,
        integrator: str,
        arnold_state: str | tuple[float, float, float],
        mode: str,
    ) -> RobotSpec: ...
    def initial_state(self, start: tuple[float, float]) -> tuple[float, float, float]: ...

@final
class WorkplaceSpec:
    def __new__(cls, width: float, height: float, cell: float) -> WorkplaceSpec: ...
    @property
    def nx(self) -> int: ...
    @property
    def ny(self) -> int: ...
    def cell_indices(self, path: _F64) -> _I64: ...
    def fold(self, path: _F64) -> _F64: ...

@final
class CandidateSet:
    def __new__(
        cls,
        ws: WorkplaceSpec,
        starts: _F64,
        horizons: _I64,
        mapped_starts: _F64,
        mapped_ends: _F64,
        coverage: _F64,
        headings: str,
    ) -> CandidateSet: ...
    def __len__(self) -> int: ...
    @staticmethod
    def concat(sets: list[CandidateSet]) -> CandidateSet: ...
    MAX_HORIZON: ClassVar[int]
    DEFAULT_MAX_RECORDS: ClassVar[int]
    PAPER_HORIZONS: ClassVar[list[int]]
    PAPER_THRESHOLD: ClassVar[float]
    @property
    def starts(self) -> _F64: ...
    @property
    def horizons(self) -> _I64: ...
    @property
    def mapped_starts(self) -> _F64: ...
    @property
    def mapped_ends(self) -> _F64: ...
    @property
    def coverage(self) -> _F64: ...
    @property
    def headings(self) -> str: ...

@final
class PlanOptions:
    def __new__(
        cls,
        target: float = ...,
        max_sections: int = ...,
        max_iterations: int = ...,
        allow_reuse: bool = False,
        min_factor: float = ...,
        avoid_walls: bool = True,
        max_points: int = ...,
    ) -> PlanOptions: ...
    @property
    def target(self) -> float: ...
    @property
    def max_sections(self) -> int: ...
    @property
    def max_iterations(self) -> int: ...
    @property
    def allow_reuse(self) -> bool: ...
    @property
    def min_factor(self) -> float: ...
    @property
    def avoid_walls(self) -> bool: ...
    @property
    def max_points(self) -> int: ...

@final
class GreedyOptions:
    def __new__(
        cls,
        k: int = ...,
        min_section: int = ...,
        scoring: str = "mixed",
        iteration_cost: float = ...,
        cut: bool = True,
        margin: float = ...,
        max_section: int = ...,
        max_scale: float | None = None,
    ) -> GreedyOptions: ...
    @property
    def k(self) -> int: ...
    @property
    def min_section(self) -> int: ...
    @property
    def scoring(self) -> str: ...
    @property
    def iteration_cost(self) -> float: ...
    @property
    def cut(self) -> bool: ...
    @property
    def margin(self) -> float: ...
    @property
    def max_section(self) -> int: ...
    @property
    def max_scale(self) -> float | None: ...

@final
class Section:
    @property
    def candidate(self) -> int: ...
    @property
    def raw_start(self) -> tuple[float, float]: ...
    @property
    def n(self) -> int: ...
    @property
    def heading(self) -> str: ...
    @property
    def used(self) -> int: ...
    @property
    def mapped_start(self) -> tuple[float, float]: ...
    @property
    def onto(self) -> tuple[float, float]: ...
    @property
    def factors(self) -> tuple[float, float]: ...
    @property
    def first_index(self) -> int: ...
    @property
    def coverage_after(self) -> float: ...

@final
class Plan:
    @property
    def path(self) -> _F64: ...
    @property
    def sections(self) -> list[Section]: ...
    @property
    def coverage(self) -> float: ...
    @property
    def iterations(self) -> int: ...
    @property
    def reached_at(self) -> int | None: ...
    @property
    def reason(self) -> str: ...
    @property
    def path_length(self) -> float: ...
    @property
    def transits(self) -> list[tuple[int, int]]: ...
    @property
    def transit_length(self) -> float: ...

def trajectory(
    robot: RobotSpec, start: tuple[float, float], n: int, max_points: int = ...
) -> _F64: ...
def states(robot: RobotSpec, start: tuple[float, float], n: int, max_points: int = ...) -> _F64: ...
def compress(ws: WorkplaceSpec, path: _F64) -> _F64: ...
def coverage(
    ws: WorkplaceSpec, path: _F64, method: str = "points", radius: float | None = None
) -> float: ...
def coverage_curve(
    ws: WorkplaceSpec, path: _F64, method: str = "points", radius: float | None = None
) -> _F64: ...
def visit_counts(ws: WorkplaceSpec, path: _F64) -> npt.NDArray[np.uint32]: ...
def contract(
    ws: WorkplaceSpec, path: _F64, target: tuple[float, float]
) -> tuple[_F64, tuple[float, float]]: ...
def build_candidates(
    robot: RobotSpec,
    ws: WorkplaceSpec,
    starts: _F64,
    horizons: list[int],
    threshold: float,
    threads: int | None = None,
    progress: _Progress = None,
    max_starts: int = ...,
    max_records: int = ...,
    max_memory: int | None = None,
) -> CandidateSet: ...
def plan(
    ws: WorkplaceSpec,
    robot: RobotSpec,
    start: tuple[float, float],
    candidates: CandidateSet,
    options: PlanOptions,
    greedy: GreedyOptions | None = None,
    progress: _Progress = None,
    map: MapSpec | None = None,
    weights: _F64 | None = None,
    choice: tuple[int, int, float] | None = None,
) -> Plan: ...
def map_sweep(
    map: MapSpec, start: tuple[float, float], step: float
) -> tuple[_F64, list[tuple[int, int]]]: ...
def map_reflect(
    map: MapSpec, start: tuple[float, float], steps: _F64, turn: bool
) -> tuple[_F64, list[tuple[int, int]]]: ...
def mirror_mapping(
    ws: WorkplaceSpec,
    robot: RobotSpec,
    start: tuple[float, float],
    n: int,
    mode: str,
    until_reflections: int | None = None,
    max_points: int = ...,
) -> dict[str, Any]: ...
def lyapunov_exponents(
    flow: FlowSpec,
    state: tuple[float, float, float],
    step: float,
    transient: float,
    time: float,
    renormalize_every: int,
) -> tuple[float, float, float]: ...
def drive_trajectory(
    plan: _F64,
    base: tuple[float, float, float, float],
    min_turn_radius: float | None,
    corners: str,
    tolerance: float,
    turn_in_place: bool,
    pinned: list[int],
    timing: tuple[float, float, int],
    progress: _Progress = None,
) -> dict[str, Any]: ...
def drive_track(
    reference: _F64,
    base: tuple[float, float, float, float],
    gains: tuple[float, float, float],
    start: tuple[float, float, float],
    noise: float,
    seed: int,
    progress: _Progress = None,
) -> dict[str, Any]: ...
def chaotic_drive_states(
    robot: RobotSpec,
    start: tuple[float, float],
    n: int,
    wheel_base: float,
    max_wheel_speed: float,
    gain: float,
    max_points: int,
) -> tuple[_F64, _F64]: ...

@final
class MapSpec:
    @property
    def nx(self) -> int: ...
    @property
    def ny(self) -> int: ...
    @property
    def resolution(self) -> float: ...
    @property
    def origin(self) -> tuple[float, float]: ...
    @property
    def width(self) -> float: ...
    @property
    def height(self) -> float: ...
    @property
    def robot_radius(self) -> float: ...
    @property
    def grid_nx(self) -> int: ...
    @property
    def grid_ny(self) -> int: ...
    def classes(self) -> _U8: ...
    def clear_pixels(self) -> npt.NDArray[np.bool_]: ...
    def cell_status(self, start: tuple[float, float], name: str) -> _U8: ...
    def pixel_status(self, start: tuple[float, float], name: str) -> _U8: ...
    def check_start(self, start: tuple[float, float], name: str) -> None: ...
    def coverage_curve(
        self,
        path: _F64,
        method: str = "points",
        radius: float | None = None,
        start: tuple[float, float] | None = None,
    ) -> _F64: ...
    def collisions(self, path: _F64, first: bool = False) -> dict[str, Any]: ...
    def clearance(self, pts: _F64) -> _F64: ...
    def clear(self, pts: _F64) -> npt.NDArray[np.bool_]: ...

def map_from_classes(
    classes: _U8,
    nx: int,
    ny: int,
    resolution: float,
    origin: tuple[float, float],
    robot_radius: float,
    cell: float,
    max_pixels: int,
) -> MapSpec: ...
def map_from_ros(
    yaml: str, robot_radius: float, cell: float, max_pixels: int
) -> tuple[MapSpec, dict[str, Any], npt.NDArray[np.int8]]: ...
def map_from_polygons(
    polygons: list[list[_F64]],
    resolution: float,
    robot_radius: float,
    cell: float,
    max_pixels: int,
    margin: float = 0.0,
) -> MapSpec: ...
