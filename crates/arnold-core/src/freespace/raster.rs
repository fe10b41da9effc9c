//! Polygons with holes on a pixel grid: validation (finite coordinates, rings of at least three
//! vertices with an area, no self-intersection, a vertex limit) and the even-odd fill by pixel
//! centres (a pixel is free when its centre lies inside the polygon).

use super::{FREE, OCCUPIED};
use crate::error::{within_limit, Error, Result};

/// The most vertices accepted over all rings (a [`Error::TooLarge`] above).
pub const MAX_VERTICES: u128 = 1_000_000;

/// Budget of segment-pair tests in the self-intersection check (a [`Error::TooLarge`] above: a
/// polygon whose edges crowd one place that much is refused rather than checked for minutes).
const MAX_PAIR_TESTS: u128 = 200_000_000;

/// A polygon: its outer ring, then its holes; each ring a list of vertices (closing vertex
/// optional).
pub type Polygon = Vec<Vec<[f64; 2]>>;

/// Drops a closing vertex equal to the first and consecutive duplicates.
fn clean_ring(ring: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let mut out: Vec<[f64; 2]> = Vec::with_capacity(ring.len());
    for &p in ring {
        if out.last() != Some(&p) {
            out.push(p);
        }
    }
    if out.len() > 1 && out.first() == out.last() {
        out.pop();
    }
    out
}

fn ring_area(r: &[[f64; 2]]) -> f64 {
    let n = r.len();
    (0..n)
        .map(|i| {
            let (a, b) = (r[i], r[(i + 1) % n]);
            a[0] * b[1] - b[0] * a[1]
        })
        .sum::<f64>()
        / 2.0
}

fn orient(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

fn on_segment(a: [f64; 2], b: [f64; 2], p: [f64; 2]) -> bool {
    p[0] >= a[0].min(b[0])
        && p[0] <= a[0].max(b[0])
        && p[1] >= a[1].min(b[1])
        && p[1] <= a[1].max(b[1])
}

/// Whether segments cross properly (each strictly separates the other's endpoints).
fn segments_cross(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> bool {
    let (o1, o2, o3, o4) = (
        orient(a, b, c),
        orient(a, b, d),
        orient(c, d, a),
        orient(c, d, b),
    );
    ((o1 > 0.0 && o2 < 0.0) || (o1 < 0.0 && o2 > 0.0))
        && ((o3 > 0.0 && o4 < 0.0) || (o3 < 0.0 && o4 > 0.0))
}

/// Whether closed segments `a b` and `c d` share a point: a proper crossing, or an endpoint of
/// one on the other.
fn segments_meet(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> bool {
    segments_cross(a, b, c, d)
        || (orient(a, b, c) == 0.0 && on_segment(a, b, c))
        || (orient(a, b, d) == 0.0 && on_segment(a, b, d))
        || (orient(c, d, a) == 0.0 && on_segment(c, d, a))
        || (orient(c, d, b) == 0.0 && on_segment(c, d, b))
}

/// Edge `(ring, index)` of a polygon.
struct Edge {
    ring: usize,
    i: usize,
    a: [f64; 2],
    b: [f64; 2],
}

/// Rejects self-intersecting rings (any two non-adjacent edges of a ring that meet) and rings of
/// one polygon that cross each other (touching at a point is allowed between rings). Edges are
/// bucketed on a uniform grid so that only nearby pairs are tested.
fn check_simple(poly_index: usize, rings: &[Vec<[f64; 2]>]) -> Result<()> {
    // Adjacent edges meet at their shared vertex only, unless the ring doubles back on itself.
    for (ri, r) in rings.iter().enumerate() {
        let n = r.len();
        for i in 0..n {
            let (p, q, s) = (r[(i + n - 1) % n], r[i], r[(i + 1) % n]);
            let back = (q[0] - p[0]) * (s[0] - q[0]) + (q[1] - p[1]) * (s[1] - q[1]) < 0.0;
            if orient(p, q, s) == 0.0 && back {
                return Err(Error::invalid(
                    "polygon",
                    format!(
                        "{poly_index}: ring {ri} intersects itself (it doubles back at ({}, {}))",
                        q[0], q[1]
                    ),
                    "simple rings (no self-intersection; holes may not cross the outer ring)",
                ));
            }
        }
    }
    let mut edges = Vec::new();
    for (ri, r) in rings.iter().enumerate() {
        for i in 0..r.len() {
            edges.push(Edge {
                ring: ri,
                i,
                a: r[i],
                b: r[(i + 1) % r.len()],
            });
        }
    }
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for e in &edges {
        for p in [e.a, e.b] {
            for k in 0..2 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
    }
    let side = (edges.len() as f64).sqrt().ceil().max(1.0) as usize;
    let size = [
        ((hi[0] - lo[0]) / side as f64).max(f64::MIN_POSITIVE),
        ((hi[1] - lo[1]) / side as f64).max(f64::MIN_POSITIVE),
    ];
    let bucket = |v: f64, k: usize| (((v - lo[k]) / size[k]) as usize).min(side - 1);
    let mut buckets: Vec<Vec<u32>> = vec![Vec::new(); side * side];
    let mut entries: u128 = 0;
    for (j, e) in edges.iter().enumerate() {
        let (x0, x1) = (bucket(e.a[0].min(e.b[0]), 0), bucket(e.a[0].max(e.b[0]), 0));
        let (y0, y1) = (bucket(e.a[1].min(e.b[1]), 1), bucket(e.a[1].max(e.b[1]), 1));
        entries += ((x1 - x0 + 1) * (y1 - y0 + 1)) as u128;
        within_limit("polygon edge-bucket entries", entries, MAX_PAIR_TESTS)?;
        for by in y0..=y1 {
            for bx in x0..=x1 {
                buckets[by * side + bx].push(j as u32);
            }
        }
    }
    let tests: u128 = buckets
        .iter()
        .map(|b| (b.len() as u128) * (b.len() as u128).saturating_sub(1) / 2)
        .sum();
    within_limit("polygon edge-pair tests", tests, MAX_PAIR_TESTS)?;
    for b in &buckets {
        for (u, &j) in b.iter().enumerate() {
            for &k in &b[u + 1..] {
                let (e, f) = (&edges[j as usize], &edges[k as usize]);
                let bad = if e.ring == f.ring {
                    let n = rings[e.ring].len();
                    let adjacent = (e.i + 1) % n == f.i || (f.i + 1) % n == e.i;
                    !adjacent && segments_meet(e.a, e.b, f.a, f.b)
                } else {
                    segments_cross(e.a, e.b, f.a, f.b)
                };
                if bad {
                    let what = if e.ring == f.ring {
                        format!("ring {} intersects itself", e.ring)
                    } else {
                        format!("rings {} and {} cross", e.ring, f.ring)
                    };
                    return Err(Error::invalid(
                        "polygon",
                        format!(
                            "{poly_index}: {what} (edges ({}, {})-({}, {}) and ({}, {})-({}, {}))",
                            e.a[0], e.a[1], e.b[0], e.b[1], f.a[0], f.a[1], f.b[0], f.b[1]
                        ),
                        "simple rings (no self-intersection; holes may not cross the outer ring)",
                    ));
                }
            }
        }
    }
    Ok(())
}

/// Validates polygons and returns them cleaned (closing and repeated vertices dropped).
pub fn validate(polygons: &[Polygon]) -> Result<Vec<Polygon>> {
    if polygons.is_empty() {
        return Err(Error::invalid(
            "polygon",
            "no polygons",
            "at least one polygon",
        ));
    }
    let total: u128 = polygons
        .iter()
        .flat_map(|p| p.iter().map(|r| r.len() as u128))
        .sum();
    within_limit("polygon vertices", total, MAX_VERTICES)?;
    let mut out = Vec::with_capacity(polygons.len());
    for (pi, poly) in polygons.iter().enumerate() {
        if poly.is_empty() {
            return Err(Error::invalid(
                "polygon",
                format!("{pi}: no rings"),
                "an outer ring",
            ));
        }
        let mut rings = Vec::with_capacity(poly.len());
        for (ri, ring) in poly.iter().enumerate() {
            if let Some(p) = ring
                .iter()
                .find(|p| !(p[0].is_finite() && p[1].is_finite()))
            {
                return Err(Error::invalid(
                    "polygon",
                    format!("{pi}, ring {ri}: vertex ({}, {})", p[0], p[1]),
                    "finite coordinates",
                ));
            }
            let r = clean_ring(ring);
            if r.len() < 3 {
                return Err(Error::invalid(
                    "polygon",
                    format!(
                        "{pi}, ring {ri} with {} distinct vertices and no area",
                        r.len()
                    ),
                    "rings of at least 3 distinct vertices enclosing an area",
                ));
            }
            rings.push(r);
        }
        check_simple(pi, &rings)?;
        // A simple ring with no area has all its vertices on one line.
        if let Some(ri) = rings.iter().position(|r| ring_area(r) == 0.0) {
            return Err(Error::invalid(
                "polygon",
                format!("{pi}, ring {ri} with no area"),
                "rings of at least 3 distinct vertices enclosing an area",
            ));
        }
        out.push(rings);
    }
    Ok(out)
}

/// The bounding box `[min x, min y]`, `[max x, max y]` of the outer rings.
pub fn bounds(polygons: &[Polygon]) -> ([f64; 2], [f64; 2]) {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in polygons {
        for v in &p[0] {
            for k in 0..2 {
                lo[k] = lo[k].min(v[k]);
                hi[k] = hi[k].max(v[k]);
            }
        }
    }
    (lo, hi)
}

/// Fills pixels of side `res` whose lower-left corner is `origin`: a pixel is [`FREE`] when its
/// centre lies inside some polygon by the even-odd rule over that polygon's rings (a centre
/// exactly on an edge counts by the half-open rule, so shared edges are counted once), else
/// [`OCCUPIED`]. Row-major `(ny, nx)`, row 0 at the bottom.
pub fn fill(
    polygons: &[Polygon],
    origin: [f64; 2],
    res: f64,
    nx: usize,
    ny: usize,
) -> Result<Vec<u8>> {
    // Crossings per row: bounded first so that a polygon of many tall edges cannot exhaust memory.
    let row_of = |y: f64| (y - origin[1]) / res - 0.5;
    let mut crossings: u128 = 0;
    for p in polygons {
        for r in p {
            for i in 0..r.len() {
                let (a, b) = (r[i], r[(i + 1) % r.len()]);
                let (lo, hi) = (row_of(a[1].min(b[1])), row_of(a[1].max(b[1])));
                crossings += (hi.ceil() - lo.ceil()).clamp(0.0, ny as f64) as u128;
            }
        }
    }
    within_limit("polygon row crossings", crossings, 50_000_000)?;
    let mut class = vec![OCCUPIED; nx * ny];
    let mut xs: Vec<Vec<f64>> = vec![Vec::new(); ny];
    for p in polygons {
        for row in xs.iter_mut() {
            row.clear();
        }
        for r in p {
            for i in 0..r.len() {
                let (a, b) = (r[i], r[(i + 1) % r.len()]);
                if a[1] == b[1] {
                    continue;
                }
                let (lo, hi) = if a[1] < b[1] { (a, b) } else { (b, a) };
                // Rows whose centre y satisfies lo.y <= y < hi.y (half-open).
                // One row of slack each way: the guard below decides.
                let first = (row_of(lo[1]).ceil() - 1.0).max(0.0);
                let last = row_of(hi[1]).ceil().min(ny as f64 - 1.0);
                let mut j = first;
                while j <= last {
                    let y = origin[1] + (j + 0.5) * res;
                    if y >= lo[1] && y < hi[1] {
                        let x = lo[0] + (y - lo[1]) * (hi[0] - lo[0]) / (hi[1] - lo[1]);
                        xs[j as usize].push(x);
                    }
                    j += 1.0;
                }
            }
        }
        for (iy, row) in xs.iter_mut().enumerate() {
            row.sort_by(f64::total_cmp);
            for pair in row.chunks_exact(2) {
                // Centres with x0 <= x < x1.
                let first = (((pair[0] - origin[0]) / res - 0.5).ceil() - 1.0).max(0.0);
                let last = ((pair[1] - origin[0]) / res - 0.5)
                    .ceil()
                    .min(nx as f64 - 1.0);
                let mut ix = first;
                while ix <= last {
                    let x = origin[0] + (ix + 0.5) * res;
                    if x >= pair[0] && x < pair[1] {
                        class[iy * nx + ix as usize] = FREE;
                    }
                    ix += 1.0;
                }
            }
        }
    }
    Ok(class)
}
