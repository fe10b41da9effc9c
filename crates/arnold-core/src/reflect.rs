//! Walks that reflect specularly at obstacle edges as well as at the map's boundary.
//!
//! A walk is given by its raw steps (displacements). Each step is moved in straight lines; where
//! a line would first come within the robot radius of an obstacle pixel or the edge (the exact
//! [`FreeSpace::first_hit`]), the walk stops just short of it, and the rest of the step, and every
//! later step, is mirrored in the line through that point normal to the obstacle (the direction
//! from the nearest point of the obstacle square, or the edge's normal). The bounce points are
//! vertices of the path, so every segment of the result is clear. This is the random walk's and
//! the raw path's reflection at the walls of a rectangle, generalised to any free space.

use crate::freespace::{FreeSpace, BORDER};

/// Most bounces within one step; a step that still collides after them ends where it is.
const MAX_BOUNCES: usize = 16;

/// The unit normal of the obstacle `hit` comes close to, pointing back into the free space.
fn normal(f: &FreeSpace, hit: &crate::freespace::Hit, dir: [f64; 2]) -> [f64; 2] {
    let p = hit.point;
    let fallback = {
        let l = dir[0].hypot(dir[1]);
        [-dir[0] / l, -dir[1] / l]
    };
    let n = if hit.kind == BORDER {
        let (w, h) = (f.width(), f.height());
        let d = [p[0], w - p[0], p[1], h - p[1]];
        let k = (0..4)
            .min_by(|&a, &b| d[a].total_cmp(&d[b]))
            .expect("four edges");
        [[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]][k]
    } else {
        let (ix, iy) = hit.pixel.expect("an obstacle hit has a pixel");
        let r = f.resolution();
        let (x0, y0) = (ix as f64 * r, iy as f64 * r);
        let c = [p[0].clamp(x0, x0 + r), p[1].clamp(y0, y0 + r)];
        let v = [p[0] - c[0], p[1] - c[1]];
        let l = v[0].hypot(v[1]);
        if l > 0.0 {
            [v[0] / l, v[1] / l]
        } else {
            fallback
        }
    };
    // A normal along the motion would not turn it back.
    if n[0] * dir[0] + n[1] * dir[1] < 0.0 {
        n
    } else {
        fallback
    }
}

/// Whether the walk may move from `p` to `q`: the segment is clear (the strict rule, tested at
/// the points the user receives; see `FreeSpace::image`).
fn may_move(f: &FreeSpace, p: [f64; 2], q: [f64; 2]) -> bool {
    f.segment_clear(p, q)
}

/// `q` if the walk may move from the clear point `p` to it, else the farthest point of the
/// segment it may move to, found by bisection (`p` itself if none).
fn clear_end(f: &FreeSpace, p: [f64; 2], q: [f64; 2]) -> [f64; 2] {
    if may_move(f, p, q) {
        return q;
    }
    let at = |t: f64| [p[0] + (q[0] - p[0]) * t, p[1] + (q[1] - p[1]) * t];
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if may_move(f, p, at(mid)) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    if lo > 0.0 {
        at(lo)
    } else {
        p
    }
}

fn mirror(v: [f64; 2], n: [f64; 2]) -> [f64; 2] {
    let d = 2.0 * (v[0] * n[0] + v[1] * n[1]);
    [v[0] - d * n[0], v[1] - d * n[1]]
}

/// The walk from the clear point `start` (local frame) by `steps`, reflected (see the module
/// documentation): the path (`start`, then the bounce points and the end of each step), the
/// index in the path of each bounce point and the step it happened in.
///
/// With `turn`, each mirror also applies to every later step (the direction of travel is
/// mirrored: the raw path seen in the mirrors, mirror mapping's fold mode); without it only the
/// rest of the step that bounced is mirrored (the position alone: the heading keeps its value,
/// mirror mapping's position mode).
pub fn reflect_walk(
    f: &FreeSpace,
    start: [f64; 2],
    steps: &[[f64; 2]],
    turn: bool,
) -> (Vec<[f64; 2]>, Vec<(usize, usize)>) {
    let mut path = vec![start];
    let mut bounces = Vec::new();
    // The composed mirrors so far, as the images of the unit vectors.
    let (mut ex, mut ey) = ([1.0, 0.0], [0.0, 1.0]);
    let mut p = start;
    for (step, d) in steps.iter().enumerate() {
        let mut rem = [ex[0] * d[0] + ey[0] * d[1], ex[1] * d[0] + ey[1] * d[1]];
        for bounce in 0..=MAX_BOUNCES {
            let q = [p[0] + rem[0], p[1] + rem[1]];
            let Some(hit) = f.first_hit(p, q) else {
                // The exact trace may accept a segment that ends on the clear boundary (at a
                // corner, after a grazing reflection, or when the rest of a step lands on the
                // mirror line) where the clear test is strict: keep only what is clear, so the
                // walk stays inside the clear space by construction.
                p = clear_end(f, p, q);
                break;
            };
            if bounce == MAX_BOUNCES {
                break;
            }
            // Stop just short of the hit, on a clear segment.
            let mut t = hit.t * (1.0 - 1e-9);
            let mut a = [p[0] + rem[0] * t, p[1] + rem[1] * t];
            let mut tries = 0;
            while t > 0.0 && !may_move(f, p, a) {
                t = if tries < 60 { t * 0.5 } else { 0.0 };
                a = [p[0] + rem[0] * t, p[1] + rem[1] * t];
                tries += 1;
            }
            if t <= 0.0 {
                a = p;
            }
            let n = normal(f, &hit, rem);
            rem = mirror([rem[0] * (1.0 - t), rem[1] * (1.0 - t)], n);
            if turn {
                ex = mirror(ex, n);
                ey = mirror(ey, n);
            }
            if a != p {
                path.push(a);
                p = a;
            }
            bounces.push((path.len() - 1, step));
        }
        if *path.last().expect("non-empty") != p {
            path.push(p);
        }
    }
    (path, bounces)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::freespace::{FREE, OCCUPIED};

    fn room() -> FreeSpace {
        // 20 x 10 pixels of 0.1 m with a 4 x 4 pixel block in the middle.
        let (nx, ny) = (20, 10);
        let mut class = vec![FREE; nx * ny];
        for iy in 3..7 {
            for ix in 8..12 {
                class[iy * nx + ix] = OCCUPIED;
            }
        }
        FreeSpace::new(nx, ny, 0.1, [0.0, 0.0], 0.05, class).unwrap()
    }

    #[test]
    fn a_straight_walk_bounces_off_the_block_and_never_collides() {
        let f = room();
        let steps = vec![[0.05, 0.0]; 200];
        let (path, bounces) = reflect_walk(&f, [0.2, 0.5], &steps, true);
        assert!(f.first_collision(&path).is_none());
        assert!(!bounces.is_empty());
        // Without turning, the walk keeps pushing into the block and stays against it.
        let (hug, _) = reflect_walk(&f, [0.2, 0.5], &steps, false);
        assert!(f.first_collision(&hug).is_none());
        assert!(hug[hug.len() - 1][0] > 0.6 && hug.iter().all(|q| q[0] <= 0.75));
        // Heading right along y = 0.5 it meets the block's left face (x = 0.8 - radius) and
        // comes straight back, then meets the left edge, and so on: x stays left of the block.
        assert!(path
            .iter()
            .all(|q| q[0] < 0.75 && (q[1] - 0.5).abs() < 1e-9));
    }

    #[test]
    fn a_walk_grazing_the_clear_boundary_stays_inside() {
        // Radius 0.25 on 0.1 m pixels: cell-aligned walls put the clear boundary on lines the
        // float steps land on exactly. A walk that creeps along the bottom edge, every step
        // dipping by 1 µm, must keep every point and segment clear (strictly more than the
        // radius), in both modes.
        let f = FreeSpace::new(30, 10, 0.1, [0.0, 0.0], 0.25, vec![FREE; 300]).unwrap();
        let steps: Vec<[f64; 2]> = (0..4000)
            .map(|i| [if i % 2 == 0 { 1e-4 } else { -1e-4 }, -1e-6])
            .collect();
        for turn in [false, true] {
            let (path, _) = reflect_walk(&f, [1.0, 0.25 + 3e-7], &steps, turn);
            assert!(f.first_collision(&path).is_none(), "turn = {turn}");
            assert!(path.iter().all(|&q| f.point_clear(q)));
        }
    }

    #[test]
    fn steps_keep_their_length_in_free_space() {
        let f = room();
        let steps = vec![[0.03, 0.04]; 3];
        let (path, bounces) = reflect_walk(&f, [0.2, 0.2], &steps, true);
        assert!(bounces.is_empty());
        assert_eq!(path.len(), 4);
        let last = path[3];
        assert!((last[0] - 0.29).abs() < 1e-12 && (last[1] - 0.32).abs() < 1e-12);
    }
}
