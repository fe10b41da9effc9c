//! Criterion benchmarks of `arnold-core`, in `benches/` (`cargo bench -p arnold-bench`). The crate
//! holds no code: it exists so that criterion is a dependency of the benches only, never of
//! `cargo test -p arnold-core`.
