//! arnold-core: complete coverage path planning for a chaotic mobile robot driven by the Arnold
//! (ABC) flow, after Li, Fang, Wang, Xia and Song (FITEE 2019), with the corrections of
//! docs/conventions.md.
//!
//! One module per concept of the paper:
//! - [`dynamics`]: Eqs. 1–6, the Arnold flow and the robot;
//! - [`integrate`]: Eq. 7, Heun (the paper's RK2), RK4, Euler;
//! - [`workplace`]: Eqs. 10–12 and the Map, grid coverage;
//! - [`contraction`]: Eqs. 13–20;
//! - [`candidates`]: Algorithm 1;
//! - [`planner`]: section 6;
//! - [`greedy`]: coverage-aware selection of the next candidate (beyond the paper);
//! - [`mirror`]: the mirror-mapping baseline of Figs. 15–16;
//! - [`lyapunov`]: the exponents of §2;
//! - [`footprint`]: coverage by segments and by a footprint radius;
//! - [`freespace`]: real workplaces (maps, polygons), the robot radius, reachability and the
//!   collision checker;
//! - [`fast`]: fast mode, vectorised polynomial sincos and the fused block search.

pub mod candidates;
pub mod contraction;
pub mod control;
pub mod dynamics;
pub mod error;
pub mod fast;
pub mod footprint;
pub mod freespace;
pub mod greedy;
pub mod integrate;
pub mod lyapunov;
pub mod mirror;
pub mod planner;
pub mod workplace;

pub use candidates::{build_candidates, Candidate, Search};
pub use contraction::{contract, Contracted};
pub use control::Control;
pub use dynamics::{Arnold, ArnoldState, Flow, Heading, Robot};
pub use error::{Error, Result};
pub use footprint::Method;
pub use freespace::{CellStatus, FreeSpace, Hit, MapWorkplace, Reach};
pub use greedy::{GreedyOptions, Scoring, Selection};
pub use integrate::{Integrator, Mode, Rhs};
pub use lyapunov::{lyapunov_exponents, LyapunovOptions};
pub use mirror::{mirror_mapping, MirrorMode, MirrorRun};
pub use planner::{plan, plan_with, Plan, PlanOptions, Section, StopReason};
pub use workplace::{Bounds, Grid, Workplace};
