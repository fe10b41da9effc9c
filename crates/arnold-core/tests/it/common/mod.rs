//! Helpers shared by the integration-test modules (not every module uses every helper).
#![allow(dead_code)]

use arnold_core::{Candidate, Robot, Workplace};

/// The paper's workplace: 20 x 20 with unit cells (400 cells).
pub fn paper_workplace() -> Workplace {
    Workplace::new(20.0, 20.0, 1.0).expect("valid workplace")
}

/// The start grid `[lo, hi]^2` with `k x k` points (row-major: y outer, x inner), built from
/// integer multiples so that the coordinates are exact where the step is.
pub fn start_grid(lo: f64, hi: f64, k: usize) -> Vec<[f64; 2]> {
    assert!(k >= 2);
    let step = (hi - lo) / (k - 1) as f64;
    let mut out = Vec::with_capacity(k * k);
    for iy in 0..k {
        for ix in 0..k {
            out.push([lo + ix as f64 * step, lo + iy as f64 * step]);
        }
    }
    out
}

/// The mapped trajectory of `robot` from `start` with `n` iterations.
pub fn mapped(ws: &Workplace, robot: &Robot, start: [f64; 2], n: usize) -> Vec<[f64; 2]> {
    ws.compress(&robot.trajectory(start, n))
}

/// Least-squares slope of `ln y` against `ln x`.
pub fn log_log_slope(xs: &[f64], ys: &[f64]) -> f64 {
    assert_eq!(xs.len(), ys.len());
    let lx: Vec<f64> = xs.iter().map(|v| v.ln()).collect();
    let ly: Vec<f64> = ys.iter().map(|v| v.ln()).collect();
    let n = lx.len() as f64;
    let mx = lx.iter().sum::<f64>() / n;
    let my = ly.iter().sum::<f64>() / n;
    let sxy: f64 = lx.iter().zip(&ly).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = lx.iter().map(|a| (a - mx) * (a - mx)).sum();
    sxy / sxx
}

/// Bitwise equality of two points.
pub fn same_bits(a: [f64; 2], b: [f64; 2]) -> bool {
    a[0].to_bits() == b[0].to_bits() && a[1].to_bits() == b[1].to_bits()
}

/// Whether `p` lies in the closed rectangle `[0, w] x [0, h]` (independent of `Workplace`).
pub fn in_rect(p: [f64; 2], w: f64, h: f64) -> bool {
    p[0] >= 0.0 && p[0] <= w && p[1] >= 0.0 && p[1] <= h
}

/// Every field of a candidate record as bits, for bit-for-bit comparisons.
pub fn bits(c: &Candidate) -> [u64; 12] {
    let b = c
        .raw_bounds
        .map_or([f64::NAN; 4], |b| [b.min[0], b.min[1], b.max[0], b.max[1]]);
    [
        c.start[0].to_bits(),
        c.start[1].to_bits(),
        c.n as u64,
        c.mapped_start[0].to_bits(),
        c.mapped_start[1].to_bits(),
        c.mapped_end[0].to_bits(),
        c.mapped_end[1].to_bits(),
        c.coverage.to_bits(),
        b[0].to_bits(),
        b[1].to_bits(),
        b[2].to_bits(),
        b[3].to_bits(),
    ]
}
