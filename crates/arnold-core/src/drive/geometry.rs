//! From a planned polyline to a drivable reference: the plan simplified within a tolerance
//! (Douglas–Peucker), then each corner either rounded by a symmetric pair of clothoids (Euler
//! spirals: the curvature ramps linearly from 0 and back, so ω stays continuous) or turned in
//! place.
//!
//! Deviation budget: with [`Corners::Round`] half the tolerance goes to the simplification and
//! half to the rounding, so every plan point lies within `tolerance` of the reference; with
//! [`Corners::Turn`] the whole tolerance goes to the simplification.

use super::Limits;
use crate::error::{Error, Result};
use crate::footprint::point_segment;

/// What happens at a corner of the simplified plan.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Corners {
    /// Round with a clothoid pair where it fits (radius ≥ the limits' turn radius, within the
    /// tolerance and half of each adjacent leg); turn in place elsewhere if allowed.
    Round,
    /// Stop and turn in place at every corner.
    Turn,
}

impl Corners {
    pub fn parse(s: &str) -> Result<Self> {
        match s {
            "round" => Ok(Corners::Round),
            "turn" => Ok(Corners::Turn),
            _ => Err(Error::invalid(
                "corners",
                format!("{s:?}"),
                "\"round\" or \"turn\"",
            )),
        }
    }
}

/// A piece of curve with curvature linear in arc length, from `k0` to `k1` over `length`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    /// Pose `(x, y, θ)` at the start.
    pub start: [f64; 3],
    pub length: f64,
    pub k0: f64,
    pub k1: f64,
    /// Index into the plan of the last simplified vertex at or before this piece.
    pub plan_index: usize,
}

/// Gauss–Legendre nodes and weights on [0, 1], 5 points (exact for polynomials of degree 9).
const GL_X: [f64; 5] = [
    0.046_910_077_030_668_004,
    0.230_765_344_947_158_45,
    0.5,
    0.769_234_655_052_841_6,
    0.953_089_922_969_332,
];
const GL_W: [f64; 5] = [
    0.118_463_442_528_094_54,
    0.239_314_335_249_683_23,
    0.284_444_444_444_444_45,
    0.239_314_335_249_683_23,
    0.118_463_442_528_094_54,
];

impl Segment {
    /// Curvature at arc length `s` from the start.
    #[inline]
    pub fn curvature(&self, s: f64) -> f64 {
        self.k0 + (self.k1 - self.k0) * (s / self.length)
    }

    /// The derivative of curvature along the arc, constant on the segment.
    #[inline]
    pub fn sharpness(&self) -> f64 {
        (self.k1 - self.k0) / self.length
    }

    /// Heading at arc length `s`: `θ0 + k0 s + κ' s²/2`.
    #[inline]
    pub fn heading(&self, s: f64) -> f64 {
        self.start[2] + self.k0 * s + 0.5 * self.sharpness() * s * s
    }

    /// Pose at `b` from the pose `p` at `a` (a ≤ b on this segment): exact on straight lines,
    /// 5-point Gauss–Legendre in sub-steps of at most 0.05 rad of turn elsewhere.
    pub fn advance(&self, p: [f64; 3], a: f64, b: f64) -> [f64; 3] {
        let h = b - a;
        if self.k0 == 0.0 && self.k1 == 0.0 {
            let th = self.start[2];
            return [p[0] + h * th.cos(), p[1] + h * th.sin(), th];
        }
        let kmax = self.k0.abs().max(self.k1.abs());
        let m = ((kmax * h / 0.05).ceil() as usize).max(1);
        let step = h / m as f64;
        let (mut x, mut y) = (p[0], p[1]);
        for j in 0..m {
            let s0 = a + j as f64 * step;
            for (xi, wi) in GL_X.iter().zip(GL_W) {
                let th = self.heading(s0 + xi * step);
                x += wi * step * th.cos();
                y += wi * step * th.sin();
            }
        }
        [x, y, self.heading(b)]
    }

    /// Pose at the end.
    pub fn end(&self) -> [f64; 3] {
        self.advance(self.start, 0.0, self.length)
    }
}

/// One manoeuvre of the reference.
#[derive(Debug, Clone, PartialEq)]
pub enum Move {
    /// Drive along a curvature-continuous chain of segments, from rest to rest.
    Drive(Vec<Segment>),
    /// Turn in place at `at` from heading `from` by `by` radians (signed).
    Spin {
        at: [f64; 2],
        from: f64,
        by: f64,
        plan_index: usize,
    },
}

/// A drivable reference path and what it took to make it.
#[derive(Debug, Clone, PartialEq)]
pub struct Reference {
    pub moves: Vec<Move>,
    /// Plan indices of the vertices kept by the simplification.
    pub vertices: Vec<usize>,
    /// Corners rounded by clothoid pairs.
    pub rounded: usize,
    /// Corners turned in place.
    pub spins: usize,
    /// Σ |Δθ| over all corners (rad): the total turning of the reference.
    pub total_turn: f64,
    /// Arc length driven (m).
    pub length: f64,
}

/// Options of [`build_reference`].
#[derive(Debug, Clone, PartialEq)]
pub struct ReferenceOptions {
    pub corners: Corners,
    /// Largest distance of a plan point from the reference (m).
    pub tolerance: f64,
    /// Whether a corner that cannot be rounded may be turned in place (else it is an error).
    pub turn_in_place: bool,
    /// Plan indices that must stay vertices and be turned in place (e.g. near obstacles).
    pub pinned: Vec<usize>,
}

/// Largest run of plan points simplified at once.
const CHUNK: usize = 1024;

/// Douglas–Peucker on `pts`, keeping the first, the last and every pinned point, iteratively.
fn simplify(pts: &[[f64; 2]], tol: f64, pinned: &[bool]) -> Vec<usize> {
    let n = pts.len();
    let mut kept = vec![false; n];
    kept[0] = true;
    kept[n - 1] = true;
    for (i, &p) in pinned.iter().enumerate() {
        kept[i] |= p;
    }
    // Anchors every CHUNK points bound the work at O(n · CHUNK) whatever the shape (plain
    // Douglas–Peucker is quadratic on adversarial polylines); each adds a corner of the plan's own.
    for i in (CHUNK..n).step_by(CHUNK) {
        kept[i] = true;
    }
    // Sharp corners (deflection over 90°) stay: Douglas–Peucker measures distances, not order,
    // and would drop a reversal whose points lie on the kept chord (there and back again).
    for i in 1..n - 1 {
        let (a, b, c) = (pts[i - 1], pts[i], pts[i + 1]);
        let dot = (b[0] - a[0]) * (c[0] - b[0]) + (b[1] - a[1]) * (c[1] - b[1]);
        if dot < 0.0 {
            kept[i] = true;
        }
    }
    let anchors: Vec<usize> = (0..n).filter(|&i| kept[i]).collect();
    let mut stack: Vec<(usize, usize)> = anchors.windows(2).map(|w| (w[0], w[1])).collect();
    while let Some((lo, hi)) = stack.pop() {
        if hi <= lo + 1 {
            continue;
        }
        let (mut far, mut best) = (lo, -1.0);
        for i in lo + 1..hi {
            let d = point_segment(pts[i], pts[lo], pts[hi]);
            if d > best {
                (far, best) = (i, d);
            }
        }
        if best > tol {
            kept[far] = true;
            stack.push((lo, far));
            stack.push((far, hi));
        }
    }
    (0..n).filter(|&i| kept[i]).collect()
}

/// `∫₀¹ cos(φσ²/2) dσ` and `∫₀¹ sin(φσ²/2) dσ`: the end of a unit-length clothoid turning φ/2.
fn unit_clothoid(phi: f64) -> (f64, f64) {
    let seg = Segment {
        start: [0.0, 0.0, 0.0],
        length: 1.0,
        k0: 0.0,
        k1: phi,
        plan_index: 0,
    };
    let e = seg.end();
    (e[0], e[1])
}

/// Builds the reference for `plan` (at least two distinct points) under `limits`.
pub fn build_reference(
    plan: &[[f64; 2]],
    limits: &Limits,
    opts: &ReferenceOptions,
) -> Result<Reference> {
    super::nonneg("tolerance", opts.tolerance)?;
    // Drop repeated points (a contraction with factor 0 collapses steps), remembering indices.
    const MERGE: f64 = 1e-9;
    let mut idx: Vec<usize> = Vec::with_capacity(plan.len());
    for (i, p) in plan.iter().enumerate() {
        if !(p[0].is_finite() && p[1].is_finite()) {
            return Err(Error::invalid(
                "plan",
                format!("row {i} = ({}, {})", p[0], p[1]),
                "finite coordinates",
            ));
        }
        match idx.last() {
            Some(&j) if (plan[j][0] - p[0]).hypot(plan[j][1] - p[1]) <= MERGE => {}
            _ => idx.push(i),
        }
    }
    if idx.len() < 2 {
        return Err(Error::invalid(
            "plan",
            format!("{} distinct point(s)", idx.len()),
            "at least two points more than 1e-9 m apart",
        ));
    }
    let pts: Vec<[f64; 2]> = idx.iter().map(|&i| plan[i]).collect();
    let mut pin = vec![false; pts.len()];
    for &p in &opts.pinned {
        if p >= plan.len() {
            return Err(Error::invalid(
                "pinned",
                p,
                format!("plan indices below {}", plan.len()),
            ));
        }
        // The first distinct point at or after p carries the pin.
        let k = idx.partition_point(|&i| i < p).min(pts.len() - 1);
        pin[k] = true;
    }
    let (dp_tol, round_tol) = match opts.corners {
        Corners::Round => (0.5 * opts.tolerance, 0.5 * opts.tolerance),
        Corners::Turn => (opts.tolerance, 0.0),
    };
    let keep = simplify(&pts, dp_tol, &pin);
    let v: Vec<[f64; 2]> = keep.iter().map(|&k| pts[k]).collect();
    let plan_idx: Vec<usize> = keep.iter().map(|&k| idx[k]).collect();
    let legs: Vec<(f64, f64)> = v
        .windows(2)
        .map(|w| {
            let (dx, dy) = (w[1][0] - w[0][0], w[1][1] - w[0][1]);
            (dx.hypot(dy), dy.atan2(dx))
        })
        .collect();
    let r_min = limits.turn_radius();

    let mut moves = Vec::new();
    let mut segs: Vec<Segment> = Vec::new();
    let (mut rounded, mut spins, mut total_turn, mut length) = (0usize, 0usize, 0.0f64, 0.0f64);
    // Where the current leg's straight part starts.
    let mut cursor = v[0];
    for k in 0..legs.len() {
        let (len, dir) = legs[k];
        let d = [dir.cos(), dir.sin()];
        // The corner at the end of this leg (vertex k + 1), if any.
        let corner = (k + 1 < legs.len()).then(|| {
            let phi = super::wrap_angle(legs[k + 1].1 - dir);
            (phi, k + 1)
        });
        let mut plan_round = None;
        let mut spin = None;
        if let Some((phi, vk)) = corner {
            let a = phi.abs();
            if a > 1e-12 {
                total_turn += a;
                let pinned = keep.get(vk).is_some_and(|&kk| pin[kk]);
                let mut fits = false;
                if opts.corners == Corners::Round && !pinned && a < std::f64::consts::PI - 1e-6 {
                    let (x1, y1) = unit_clothoid(a);
                    let t1 = x1 + y1 * (0.5 * a).tan();
                    let d1 = y1 / (0.5 * a).cos();
                    let avail = 0.5 * len.min(legs[k + 1].0);
                    let lam = (avail / t1).min(round_tol / d1);
                    if lam / a >= r_min {
                        fits = true;
                        plan_round = Some((phi, lam, lam * t1, vk));
                    }
                }
                if !fits {
                    if !opts.turn_in_place {
                        let p = v[vk];
                        return Err(Error::invalid(
                            "min_turn_radius",
                            r_min,
                            format!(
                                "a radius the corner at plan row {} ({:.3}, {:.3}, turning {:.1} deg) \
                                 can take within the tolerance; allow turns in place, raise the \
                                 tolerance or lower min_turn_radius",
                                plan_idx[vk],
                                p[0],
                                p[1],
                                a.to_degrees()
                            ),
                        ));
                    }
                    spin = Some((phi, vk));
                }
            }
        }
        // Straight part of this leg: from cursor to the corner's tangent point (or the vertex).
        let end_cut = plan_round.map_or(0.0, |(_, _, t, _)| t);
        let end = [v[k + 1][0] - end_cut * d[0], v[k + 1][1] - end_cut * d[1]];
        let straight = (end[0] - cursor[0]).hypot(end[1] - cursor[1]);
        if straight > 1e-12 {
            segs.push(Segment {
                start: [cursor[0], cursor[1], dir],
                length: straight,
                k0: 0.0,
                k1: 0.0,
                plan_index: plan_idx[k],
            });
            length += straight;
        }
        cursor = v[k + 1];
        if let Some((phi, lam, t, vk)) = plan_round {
            let kmax = phi.signum() * phi.abs() / lam;
            let first = Segment {
                start: [end[0], end[1], dir],
                length: lam,
                k0: 0.0,
                k1: kmax,
                plan_index: plan_idx[vk - 1],
            };
            let mid = first.end();
            segs.push(first);
            segs.push(Segment {
                start: mid,
                length: lam,
                k0: kmax,
                k1: 0.0,
                plan_index: plan_idx[vk],
            });
            length += 2.0 * lam;
            rounded += 1;
            let out = legs[k + 1].1;
            cursor = [v[vk][0] + t * out.cos(), v[vk][1] + t * out.sin()];
        }
        if let Some((phi, vk)) = spin {
            if !segs.is_empty() {
                moves.push(Move::Drive(std::mem::take(&mut segs)));
            }
            moves.push(Move::Spin {
                at: v[vk],
                from: dir,
                by: phi,
                plan_index: plan_idx[vk],
            });
            spins += 1;
        }
    }
    if !segs.is_empty() {
        moves.push(Move::Drive(segs));
    }
    Ok(Reference {
        moves,
        vertices: plan_idx,
        rounded,
        spins,
        total_turn,
        length,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn opts(corners: Corners, tolerance: f64) -> ReferenceOptions {
        ReferenceOptions {
            corners,
            tolerance,
            turn_in_place: true,
            pinned: vec![],
        }
    }

    #[test]
    fn unit_clothoid_matches_fresnel_series() {
        // ∫₀¹ cos(aσ²) = Σ (-1)^n a^{2n} / ((2n)! (4n+1)), with a = φ/2.
        for phi in [0.1f64, 1.0, 2.5, 3.0] {
            let a = phi / 2.0;
            let (mut c, mut s) = (0.0, 0.0);
            // Direct series: cos part Σ_{n} (-1)^n a^{2n}/((2n)!(4n+1)); sin part
            // Σ (-1)^n a^{2n+1}/((2n+1)!(4n+3)).
            let mut fact = 1.0f64;
            for m in 0..40u32 {
                if m > 0 {
                    fact *= m as f64;
                }
                let pw = a.powi(m as i32) / fact / (2.0 * m as f64 + 1.0);
                let sign = if (m / 2) % 2 == 0 { 1.0 } else { -1.0 };
                if m % 2 == 0 {
                    c += sign * pw;
                } else {
                    s += sign * pw;
                }
            }
            let (x, y) = unit_clothoid(phi);
            assert!((x - c).abs() < 1e-13 && (y - s).abs() < 1e-13, "phi {phi}");
        }
    }

    #[test]
    fn square_corner_is_rounded_within_tolerance() {
        let plan = [[0.0, 0.0], [2.0, 0.0], [2.0, 2.0]];
        let r = build_reference(&plan, &Limits::default(), &opts(Corners::Round, 0.1)).unwrap();
        assert_eq!((r.rounded, r.spins), (1, 0));
        assert!((r.total_turn - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        let Move::Drive(segs) = &r.moves[0] else {
            panic!()
        };
        assert_eq!(segs.len(), 4);
        // Curvature is continuous along the chain and the chain is continuous in pose.
        for w in segs.windows(2) {
            let e = w[0].end();
            assert!((e[0] - w[1].start[0]).abs() < 1e-12 && (e[1] - w[1].start[1]).abs() < 1e-12);
            assert!((super::super::wrap_angle(e[2] - w[1].start[2])).abs() < 1e-12);
            assert_eq!(w[0].k1, w[1].k0);
        }
        // The corner (2, 0) is 0.05 from the curve (half the tolerance goes to rounding).
        let mid = segs[1].end();
        assert!(((mid[0] - 2.0).hypot(mid[1]) - 0.05).abs() < 1e-12);
        let last = segs[3];
        let e = last.end();
        assert!((e[0] - 2.0).abs() < 1e-12 && (e[1] - 2.0).abs() < 1e-12);
    }

    #[test]
    fn turn_mode_spins_at_every_corner() {
        let plan = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        let r = build_reference(&plan, &Limits::default(), &opts(Corners::Turn, 0.0)).unwrap();
        assert_eq!((r.rounded, r.spins), (0, 2));
        assert_eq!(r.moves.len(), 5);
        assert!((r.length - 3.0).abs() < 1e-15);
    }

    #[test]
    fn cusp_and_pins_are_turned_in_place() {
        let plan = [[0.0, 0.0], [1.0, 0.0], [0.0, 0.0]];
        let r = build_reference(&plan, &Limits::default(), &opts(Corners::Round, 0.1)).unwrap();
        assert_eq!(r.spins, 1);
        let plan = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]];
        let mut o = opts(Corners::Round, 0.1);
        o.pinned = vec![1];
        let r = build_reference(&plan, &Limits::default(), &o).unwrap();
        assert_eq!((r.rounded, r.spins), (0, 1));
    }

    #[test]
    fn too_tight_a_corner_without_turns_in_place_is_an_error() {
        let plan = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]];
        let limits = Limits {
            min_turn_radius: Some(5.0),
            ..Limits::default()
        };
        let mut o = opts(Corners::Round, 0.1);
        o.turn_in_place = false;
        let e = build_reference(&plan, &limits, &o).unwrap_err();
        assert!(e.to_string().contains("min_turn_radius"), "{e}");
    }

    #[test]
    fn bad_plans_are_rejected() {
        let l = Limits::default();
        let o = opts(Corners::Round, 0.1);
        assert!(build_reference(&[[1.0, 1.0], [1.0, 1.0]], &l, &o).is_err());
        assert!(build_reference(&[[0.0, 0.0], [1e-300, 0.0]], &l, &o).is_err());
        assert!(build_reference(&[[1.0, f64::NAN], [1.0, 1.0]], &l, &o).is_err());
    }

    #[test]
    fn reversals_survive_the_simplification() {
        let plan = [[0.0, 0.0], [1.0, 0.0], [0.0, 0.0], [1.0, 0.0]];
        let r = build_reference(&plan, &Limits::default(), &opts(Corners::Round, 0.1)).unwrap();
        assert_eq!(r.vertices, vec![0, 1, 2, 3]);
        assert_eq!(r.spins, 2);
        assert!((r.length - 3.0).abs() < 1e-12);
        assert!((r.total_turn - 2.0 * std::f64::consts::PI).abs() < 1e-12);
    }
}
