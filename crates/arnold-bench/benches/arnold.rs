//! Criterion benchmarks of the core: `cargo bench -p arnold-bench [-- <group>]`.
//!
//! - `integrate`: steps/s of one trajectory (exact, fast) and of a block of 16 (fast);
//! - `coverage`: points/s of `Workplace::coverage` on a mapped path;
//! - `contraction`: points/s of `contract`;
//! - `algorithm1`: starts/s of the paper's full Algorithm 1 (10,201 starts, horizons
//!   800..=1900 step 100), exact and fast, on 1 and 2 threads.
//!
//! The SIMD path of fast mode is the detected one unless `ARNOLD_SIMD` says otherwise.

use std::hint::black_box;
use std::time::Duration;

use criterion::{
    criterion_group, criterion_main, BenchmarkId, Criterion, SamplingMode, Throughput,
};

use arnold_core::fast::{self, Kernel};
use arnold_core::{build_candidates, contract, Control, Mode, Robot, Search, Workplace};

const N: usize = 1900;

fn robots() -> [(&'static str, Robot); 2] {
    [
        ("exact", Robot::default()),
        (
            "fast",
            Robot {
                mode: Mode::Fast,
                ..Robot::default()
            },
        ),
    ]
}

fn paper_starts() -> Vec<[f64; 2]> {
    (0..=100)
        .flat_map(|i| (0..=100).map(move |j| [i as f64 * 0.1, j as f64 * 0.1]))
        .collect()
}

fn integrate(c: &mut Criterion) {
    let mut g = c.benchmark_group("integrate");
    g.throughput(Throughput::Elements(N as u64));
    let mut out = Vec::with_capacity(N + 1);
    for (name, robot) in robots() {
        g.bench_function(BenchmarkId::new("one trajectory", name), |b| {
            b.iter(|| {
                robot.trajectory_into(black_box([3.0, 4.0]), N, &mut out);
                black_box(&out);
            })
        });
    }
    let kernel = Kernel::of(&Robot::default()).expect("arnold");
    let starts: Vec<[f64; 2]> = (0..fast::LANES)
        .map(|i| [0.5 * i as f64, 10.0 - 0.5 * i as f64])
        .collect();
    let (mut xs, mut ys) = (Vec::new(), Vec::new());
    g.throughput(Throughput::Elements((N * fast::LANES) as u64));
    g.bench_function(
        BenchmarkId::new(format!("block of {}", fast::LANES), "fast"),
        |b| {
            b.iter(|| {
                kernel
                    .block_into(black_box(&starts), N, &mut xs, &mut ys)
                    .expect("block");
                black_box((&xs, &ys));
            })
        },
    );
    g.finish();
}

fn mapped_path(ws: &Workplace) -> Vec<[f64; 2]> {
    ws.compress(&Robot::default().trajectory([3.0, 4.0], N))
}

fn coverage(c: &mut Criterion) {
    let ws = Workplace::new(20.0, 20.0, 1.0).expect("workplace");
    let path = mapped_path(&ws);
    let mut g = c.benchmark_group("coverage");
    g.throughput(Throughput::Elements(path.len() as u64));
    g.bench_function("points, 20 x 20", |b| {
        b.iter(|| black_box(ws.coverage(black_box(&path))))
    });
    g.finish();
}

fn contraction(c: &mut Criterion) {
    let ws = Workplace::new(20.0, 20.0, 1.0).expect("workplace");
    let path = mapped_path(&ws);
    let mut g = c.benchmark_group("contraction");
    g.throughput(Throughput::Elements(path.len() as u64));
    g.bench_function("contract onto (7, 13)", |b| {
        b.iter(|| black_box(contract(&ws, black_box(&path), [7.0, 13.0]).expect("contract")))
    });
    g.finish();
}

fn algorithm1(c: &mut Criterion) {
    let ws = Workplace::new(20.0, 20.0, 1.0).expect("workplace");
    let search = Search::paper();
    let starts = paper_starts();
    let mut g = c.benchmark_group("algorithm1");
    g.throughput(Throughput::Elements(starts.len() as u64));
    g.sample_size(10);
    g.sampling_mode(SamplingMode::Flat);
    g.warm_up_time(Duration::from_secs(1));
    for (name, robot) in robots() {
        // The exact search takes seconds per run.
        g.measurement_time(Duration::from_secs(if name == "exact" { 40 } else { 4 }));
        for threads in [1, 2] {
            g.bench_function(BenchmarkId::new(name, format!("{threads} threads")), |b| {
                b.iter(|| {
                    black_box(
                        build_candidates(
                            &robot,
                            &ws,
                            black_box(&starts),
                            &search,
                            Some(threads),
                            &Control::new(),
                        )
                        .expect("search"),
                    )
                })
            });
        }
    }
    g.finish();
}

criterion_group!(benches, integrate, coverage, contraction, algorithm1);
criterion_main!(benches);
