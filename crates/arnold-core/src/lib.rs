//! arnold-core: complete coverage path planning for a chaotic mobile robot driven by the Arnold
//! (ABC) flow, after Li, Fang, Wang, Xia and Song (FITEE 2019), with the corrections of
//! docs/conventions.md.
//!
//! One module per concept of the paper:
//! - [`dynamics`]: Eqs. 1–6, the Arnold flow and the robot;
//! - [`flows`]: other chaotic flows (Lorenz, Chen, Lü, Rössler, Chua, Sprott) and their time scale;
//! - [`simulate`]: the robot's trajectories in its mode (exact or fast);
//! - [`integrate`]: Eq. 7, Heun (the paper's RK2), RK4, Euler;
//! - [`workplace`]: Eqs. 10–12 and the Map, grid coverage;
//! - [`contraction`]: Eqs. 13–20;
//! - [`records`]: the records of Algorithm 1, their search parameters and scoring;
//! - [`candidates`]: Algorithm 1 (the exact search, or the fast one of [`fast`]);
//! - [`planner`]: section 6, the section loop;
//! - [`selection`]: how the planner picks the next candidate (nearest or greedy) and its options;
//! - [`nearest`]: nearness, the distance and tie rule both selections share, and the paper's rule;
//! - [`greedy`]: coverage-aware selection of the next candidate (beyond the paper);
//! - [`mirror`]: the mirror-mapping baseline of Figs. 15–16;
//! - [`lyapunov`]: the exponents of §2;
//! - [`drive`]: the two-wheeled robot of Eqs. 4–5, timed trajectories and tracking;
//! - [`footprint`]: coverage by segments and by a footprint radius;
//! - [`freespace`]: real workplaces (maps, polygons), the robot radius, reachability and the
//!   collision checker;
//! - [`fast`]: fast mode, vectorised polynomial sincos and the fused block search.

pub mod candidates;
pub mod contraction;
pub mod control;
pub mod drive;
pub mod dynamics;
pub mod error;
pub mod fast;
pub mod flows;
pub mod footprint;
pub mod freespace;
pub mod greedy;
pub mod integrate;
pub mod lyapunov;
pub mod mirror;
pub mod nearest;
pub mod planner;
pub mod pool;
pub mod records;
pub mod reflect;
pub mod selection;
pub mod simulate;
pub mod transit;
pub mod workplace;

pub use candidates::{build_candidates, Candidate, Search};
pub use contraction::{contract, Contracted};
pub use control::Control;
pub use dynamics::{Arnold, ArnoldState, Flow, Heading, Robot};
pub use error::{Error, Result};
pub use flows::{Chen, Chua, Diode, Lorenz, Lu, Rossler, Scaled, Sprott};
pub use footprint::Method;
pub use freespace::{CellStatus, FreeSpace, Hit, MapWorkplace, Reach};
pub use integrate::{Integrator, Mode, Rhs};
pub use lyapunov::{lyapunov_exponents, LyapunovOptions};
pub use mirror::{mirror_mapping, MirrorMode, MirrorRun};
pub use planner::{
    plan, plan_job, plan_on_map, plan_with, Job, Plan, PlanOptions, Section, StopReason, Transit,
};
pub use selection::{GreedyOptions, Scoring, Selection};
pub use workplace::{Bounds, Grid, Workplace};
