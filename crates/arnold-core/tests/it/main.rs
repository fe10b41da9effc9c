//! The integration tests of arnold-core, one module per subject, linked as one test binary (one
//! link instead of one per file keeps a cold `cargo test` short).

mod common;

mod candidates;
mod contraction;
mod fast;
mod flows;
mod integrate;
mod layout;
mod lyapunov;
mod mirror;
mod planner;
mod proptest_geometry;
mod workplace;
