use super::*;
use crate::footprint::Method;
use crate::workplace::Workplace;

/// A seeded stream of uniform numbers in [0, 1) (a 64-bit LCG's top 53 bits).
fn uniform(mut seed: u64) -> impl FnMut() -> f64 {
    move || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A map from text rows, top row first: '.' free, '#' occupied, '?' unknown.
fn map(rows: &[&str], res: f64, radius: f64) -> FreeSpace {
    let ny = rows.len();
    let nx = rows[0].len();
    let mut class = vec![FREE; nx * ny];
    for (r, row) in rows.iter().enumerate() {
        for (ix, ch) in row.chars().enumerate() {
            class[(ny - 1 - r) * nx + ix] = match ch {
                '#' => OCCUPIED,
                '?' => UNKNOWN,
                _ => FREE,
            };
        }
    }
    FreeSpace::new(nx, ny, res, [0.0, 0.0], radius, class).unwrap()
}

/// Brute-force distance from `p` to the obstacles and the edge.
fn brute_clearance(f: &FreeSpace, p: [f64; 2]) -> f64 {
    let mut best = p[0]
        .min(f.width() - p[0])
        .min(p[1])
        .min(f.height() - p[1])
        .max(0.0);
    for iy in 0..f.ny() {
        for ix in 0..f.nx() {
            if f.classes()[iy * f.nx() + ix] != FREE {
                best = best.min(point_box(p, f.pixel_box(ix, iy)));
            }
        }
    }
    best
}

#[test]
fn clearance_is_exact() {
    let f = map(&["....", ".#..", "...."], 1.0, 0.0);
    // The occupied pixel is [1, 2] x [1, 2]; (3.0, 1.5) is 1 from it and 1 from the right edge.
    assert_eq!(f.clearance([3.0, 1.5]), 1.0);
    assert_eq!(f.clearance([2.6, 2.6]), brute_clearance(&f, [2.6, 2.6]));
    assert_eq!(f.clearance([-1.0, 1.0]), 0.0);
}

#[test]
fn a_segment_through_a_thin_wall_is_caught_though_both_ends_are_clear() {
    // A wall one pixel (0.05 m) thick at x in [0.5, 0.55].
    let rows: Vec<String> = (0..20)
        .map(|_| (0..20).map(|ix| if ix == 10 { '#' } else { '.' }).collect())
        .collect();
    let rows: Vec<&str> = rows.iter().map(|s| s.as_str()).collect();
    let f = map(&rows, 0.05, 0.0);
    let (a, b) = ([0.3, 0.52], [0.8, 0.52]);
    assert!(f.point_clear(a) && f.point_clear(b));
    let h = f.first_hit(a, b).unwrap();
    assert_eq!(h.kind, OCCUPIED);
    assert_eq!(h.pixel, Some((10, 10)));
    // The hit is where the distance reaches radius + TANGENCY.
    assert!((h.point[0] - (0.5 - TANGENCY)).abs() < 1e-12, "{h:?}");
    assert!((h.t - (0.4 - TANGENCY / 0.5)).abs() < 1e-12);
    // With a radius, the hit comes r earlier.
    let f = FreeSpace::new(20, 20, 0.05, [0.0; 2], 0.1, f.classes().to_vec()).unwrap();
    let h = f.first_hit(a, b).unwrap();
    assert!((h.point[0] - (0.4 - TANGENCY)).abs() < 1e-12, "{h:?}");
}

#[test]
fn the_edge_counts_as_an_obstacle() {
    let f = map(&["....", "....", "...."], 1.0, 0.5);
    assert!(f.point_clear([2.0, 1.5]));
    assert!(
        !f.point_clear([0.5, 1.5]),
        "exactly r from the edge is a collision"
    );
    let h = f.first_hit([2.0, 1.5], [9.0, 1.5]).unwrap();
    assert_eq!(h.kind, BORDER);
    assert!((h.point[0] - (3.5 - TANGENCY)).abs() < 1e-12);
}

#[test]
fn erosion_and_reachability_on_a_hand_worked_map() {
    // Two rooms joined by a door one pixel wide (pixel side 1): a robot of radius 0.4 passes
    // (the door's centre is 0.5 from both jambs), one of radius 0.5 does not.
    let rows = [
        "#########",
        "#...#...#",
        "#.......#",
        "#...#...#",
        "#########",
    ];
    let thin = map(&rows, 1.0, 0.4);
    let la = thin.attach([2.5, 2.5]).unwrap();
    let lb = thin.attach([6.5, 2.5]).unwrap();
    assert_eq!(la, lb);
    // The door pixel's centre is exactly 0.5 from both jambs: not clear for r = 0.5, so the rooms
    // (whose middle pixels are 1 from the walls) fall apart.
    let fat = map(&rows, 1.0, 0.5);
    let (la, lb) = (
        fat.attach([2.5, 2.5]).unwrap(),
        fat.attach([6.5, 2.5]).unwrap(),
    );
    assert_ne!(la, lb);
    assert_eq!(fat.safe_labels()[2 * 9 + 4], 0);
    let mid = map(&rows, 1.0, 0.45);
    assert_eq!(mid.safe_labels()[2 * 9 + 4], mid.safe_labels()[2 * 9 + 2]);
    assert!(mid.safe_labels()[2 * 9 + 4] != 0);
}

#[test]
fn cells_are_classified_for_a_start() {
    // Left room 3 x 3 pixels, right room 3 x 3, door of width 1 pixel, and a sealed room.
    let rows = [
        "###########",
        "#...#...#.#",
        "#.......#.#",
        "#...#...#.#",
        "###########",
    ];
    let f = map(&rows, 1.0, 0.45);
    let mw = MapWorkplace::new(f, 1.0).unwrap();
    let reach = mw.reach("start", [2.5, 2.5]).unwrap();
    let at = |x: usize, y: usize| reach.status[y * 11 + x];
    assert_eq!(at(2, 2), CellStatus::Reachable);
    assert_eq!(at(6, 2), CellStatus::Reachable);
    assert_eq!(at(9, 2), CellStatus::Enclosed);
    assert_eq!(at(0, 0), CellStatus::Blocked);
    // The doorway pixel's centre is 0.5 from both jambs: clear for r = 0.45.
    assert_eq!(at(4, 2), CellStatus::Reachable);
    // A robot too wide for the door: the right room is behind a narrow passage, the sealed room
    // still enclosed.
    let f = map(&rows, 1.0, 0.5);
    let mw = MapWorkplace::new(f, 1.0).unwrap();
    let reach = mw.reach("start", [2.5, 2.5]).unwrap();
    assert_eq!(reach.status[2 * 11 + 6], CellStatus::Narrow);
    assert_eq!(reach.status[2 * 11 + 9], CellStatus::Blocked);
    assert_eq!(reach.status[2 * 11 + 2], CellStatus::Reachable);
}

#[test]
fn a_narrow_door_leaves_the_far_room_unreachable_with_the_reason() {
    // Pixel 0.1 m; the door is 2 pixels (0.2 m) wide; the robot radius 0.15 needs 0.3 m.
    let mut rows = vec!["#".repeat(41)];
    for y in 0..19 {
        let door = (8..10).contains(&y);
        let mut r = String::from("#");
        r += &".".repeat(19);
        r.push(if door { '.' } else { '#' });
        r += &".".repeat(19);
        r.push('#');
        rows.push(r);
    }
    rows.push("#".repeat(41));
    let rows: Vec<&str> = rows.iter().map(|s| s.as_str()).collect();
    let f = map(&rows, 0.1, 0.15);
    let mw = MapWorkplace::new(f, 0.5).unwrap();
    let reach = mw.reach("start", [1.0, 1.0]).unwrap();
    let g = mw.grid();
    let cell = |x: f64, y: f64| reach.status[g.cell_index([x, y]).unwrap()];
    assert_eq!(cell(1.0, 1.0), CellStatus::Reachable);
    assert_eq!(cell(3.0, 1.0), CellStatus::Narrow);
    // With a robot that fits (0.04 < 0.05, the distance from the door pixels' centres to the
    // jambs), the far room is reachable; at exactly 0.05 it is not (a tangency is a collision).
    let f = map(&rows, 0.1, 0.05);
    let mw = MapWorkplace::new(f, 0.5).unwrap();
    let reach = mw.reach("start", [1.0, 1.0]).unwrap();
    assert_eq!(
        reach.status[mw.grid().cell_index([3.0, 1.0]).unwrap()],
        CellStatus::Narrow
    );
    let f = map(&rows, 0.1, 0.04);
    let mw = MapWorkplace::new(f, 0.5).unwrap();
    let reach = mw.reach("start", [1.0, 1.0]).unwrap();
    assert_eq!(
        reach.status[mw.grid().cell_index([3.0, 1.0]).unwrap()],
        CellStatus::Reachable
    );
}

#[test]
fn a_start_in_an_obstacle_or_near_it_is_an_error() {
    let f = map(&["....", ".#?.", "...."], 1.0, 0.2);
    let mw = MapWorkplace::new(f, 1.0).unwrap();
    for p in [[1.5, 1.5], [2.5, 1.5], [1.9, 0.9], [0.1, 0.5]] {
        let e = mw.reach("start", p).unwrap_err().to_string();
        assert!(e.contains("invalid start"), "{e}");
    }
    assert!(mw.reach("start", [0.5, 0.5]).is_ok());
}

#[test]
fn masked_coverage_counts_reachable_cells_only() {
    let ws = Workplace::new(4.0, 1.0, 1.0).unwrap();
    let counted = [true, false, true, true];
    let path = [[0.5, 0.5], [1.5, 0.5], [2.5, 0.5]];
    let c = coverage_curve_counted(&ws, &counted, &path, Method::Points);
    assert_eq!(c, vec![1.0 / 3.0, 1.0 / 3.0, 2.0 / 3.0]);
}

/// The checker against dense sampling on pseudo-random maps and segments: a sampled point
/// within r means the checker reports a hit no later than it; a reported hit is within r (up to
/// rounding) and no earlier sample is.
#[test]
fn checker_matches_dense_sampling() {
    let mut next = uniform(99);
    for case in 0..300 {
        let (nx, ny) = (3 + (next() * 10.0) as usize, 3 + (next() * 10.0) as usize);
        let res = 0.05 + next() * 0.5;
        let density = next() * 0.4;
        let class: Vec<u8> = (0..nx * ny)
            .map(|_| if next() < density { OCCUPIED } else { FREE })
            .collect();
        let r = if case % 4 == 0 {
            0.0
        } else {
            next() * 2.0 * res
        };
        let f = FreeSpace::new(nx, ny, res, [0.0; 2], r, class).unwrap();
        let (w, h) = (f.width(), f.height());
        for _ in 0..10 {
            let a = [next() * w, next() * h];
            let b = if next() < 0.2 {
                a
            } else {
                [next() * w, next() * h]
            };
            let hit = f.first_hit(a, b);
            let k = 2000;
            let first_sample = (0..=k).find(|&j| {
                let s = j as f64 / k as f64;
                let p = [a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1])];
                brute_clearance(&f, p) <= r
            });
            if let Some(j) = first_sample {
                let h = hit.unwrap_or_else(|| panic!("case {case}: sample {j} within r missed"));
                assert!(h.t <= j as f64 / k as f64 + 1e-9, "case {case}: hit late");
            }
            if let Some(h) = hit {
                assert!(
                    brute_clearance(&f, h.point) <= r + 1e-9,
                    "case {case}: {h:?}"
                );
                let len = (b[0] - a[0]).hypot(b[1] - a[1]);
                // No sample before the hit is inside r by more than the sampling step.
                for j in 0..=k {
                    let s = j as f64 / k as f64;
                    if s >= h.t {
                        break;
                    }
                    let p = [a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1])];
                    assert!(
                        brute_clearance(&f, p) > r - 1e-9,
                        "case {case}: sample {j} before the hit at {} is within r",
                        h.t
                    );
                }
                let _ = len;
            }
        }
    }
}

/// One strict rule: a segment is clear only if both of its ends are (a segment ending exactly
/// on the boundary of the clear space is not clear), and a planner's test of a local point is
/// the checker's test of the map point the user gets for it, also with origins of UTM size,
/// where `x + origin − origin` rounds by more than the tangency margin.
#[test]
fn one_strict_rule_in_one_frame() {
    let mut next = uniform(7);
    // A wall on a pixel line: pixels x < 4 occupied, resolution 0.05, so the wall's face is
    // x = 0.2 and the clear boundary (radius 0.24) is x = 0.44 (+ TANGENCY).
    for origin in [[0.0, 0.0], [-3.7, 12.1], [512_345.3, 5_123_456.7]] {
        let (nx, ny) = (40, 40);
        let class: Vec<u8> = (0..nx * ny)
            .map(|i| if i % nx < 4 { OCCUPIED } else { FREE })
            .collect();
        let f = FreeSpace::new(nx, ny, 0.05, origin, 0.24, class).unwrap();
        let mut near = 0;
        for case in 0..4000 {
            // b on (or within a few nm of) the clear boundary of the wall or of the corner the
            // wall makes with the map's bottom edge.
            let y = if case % 2 == 0 {
                0.5 + next() * 1.0
            } else {
                0.24 + (next() - 0.5) * 1e-8
            };
            let b = [0.2 + 0.24 + TANGENCY + (next() - 0.5) * 4e-9, y];
            let a = [0.6 + next() * 1.0, 0.3 + next() * 1.4];
            let seg = f.segment_clear(a, b);
            assert!(
                !seg || (f.point_clear(a) && f.point_clear(b)),
                "{a:?} {b:?}"
            );
            // The local test of b is the checker's test of the map point the user receives.
            assert_eq!(f.point_clear(b), f.map_point_clear(f.to_map(b)), "{b:?}");
            let mapped = [f.to_map(a), f.to_map(b)];
            assert_eq!(
                seg,
                f.map_collisions(&mapped, true).is_empty(),
                "{a:?} {b:?}"
            );
            near += usize::from(f.point_clear(b));
        }
        // The cases straddle the boundary: some ends are clear and some not.
        assert!(near > 100 && near < 3900, "{near}");
    }
}

#[test]
fn a_segment_ending_on_the_boundary_is_not_clear() {
    // Radius 0.5 on pixel side 1: the clear boundary of the wall at x = 1 is x = 1.5 + TANGENCY.
    let f = map(&["#....", "#....", "#...."], 1.0, 0.5);
    // The last point of the line y = 1.5 that is not clear, found ulp by ulp in the predicate's
    // own arithmetic (1.5 + TANGENCY − 1 need not round to 0.5 + TANGENCY): it lies on the
    // documented boundary, within a few ulps.
    let mut x = 1.5 + TANGENCY - 1e-13;
    assert!(!f.point_clear([x, 1.5]));
    while !f.point_clear([f64::from_bits(x.to_bits() + 1), 1.5]) {
        x = f64::from_bits(x.to_bits() + 1);
    }
    assert!((x - (1.5 + TANGENCY)).abs() < 1e-14, "{x}");
    let b = [x, 1.5];
    assert!(!f.point_clear(b) && f.point_clear([f64::from_bits(x.to_bits() + 1), 1.5]));
    // Many a (with a + (b − a) ≠ b in floating point) all end exactly at b.
    for k in 0..200 {
        let a = [2.0 + k as f64 * 0.0137, 1.0 + k as f64 * 0.0049];
        assert!(!f.segment_clear(a, b), "{a:?}");
    }
}

/// The clear disc: every segment between two points less than `clear_radius(p)` from `p` is
/// clear by the one rule (also with origins of UTM size), the radius is never more than the exact
/// clearance less the reach, and it is not idly small: at most the pixel bound's two diagonals
/// and the slack below the exact clearance, so a planner skipping tests inside it skips many.
#[test]
fn every_segment_in_the_clear_disc_is_clear() {
    let mut next = uniform(7);
    let mut opened = 0usize;
    for case in 0..200 {
        let (nx, ny) = (8 + (next() * 16.0) as usize, 8 + (next() * 16.0) as usize);
        let res = 0.05 + next() * 0.3;
        let density = next() * 0.15;
        let class: Vec<u8> = (0..nx * ny)
            .map(|_| if next() < density { OCCUPIED } else { FREE })
            .collect();
        let r = next() * res;
        let origin = [[0.0, 0.0], [3.7, -12.25], [512_345.6, 5_402_311.9]][case % 3];
        let f = FreeSpace::new(nx, ny, res, origin, r, class).unwrap();
        let (w, h) = (f.width(), f.height());
        for _ in 0..20 {
            let p = [next() * w, next() * h];
            let rho = f.clear_radius(p);
            let exact = brute_clearance(&f, f.image(p)) - f.reach();
            assert!(
                rho <= exact,
                "case {case}: radius {rho} > clearance {exact} at {p:?}"
            );
            assert!(
                rho >= exact - 2.0 * std::f64::consts::SQRT_2 * res - f.disc_slack() - 1e-12,
                "case {case}: radius {rho} idly below clearance {exact} at {p:?}"
            );
            if rho <= 0.0 {
                continue;
            }
            opened += 1;
            for _ in 0..10 {
                let mut inside = || {
                    let (t, u) = (next() * std::f64::consts::TAU, next().sqrt() * rho);
                    [p[0] + u * t.cos(), p[1] + u * t.sin()]
                };
                let (a, b) = (inside(), inside());
                assert!(
                    f.segment_clear(a, b),
                    "case {case}: {a:?} -> {b:?} in the disc of {p:?}"
                );
            }
        }
    }
    assert!(opened > 500, "only {opened} of 4,000 points opened a disc");
}

/// The exact clearance skips the run of free pixels nearer than the nearest obstacle centre in
/// each row: it is still the brute-force minimum over every obstacle pixel and the edge, at pixel
/// centres (where the start is chosen) and anywhere, on open and cluttered maps (to the rounding
/// of the scanned box's bounds: an obstacle at the edge's distance to within ulps may fall
/// outside it, as before the skip).
#[test]
fn clearance_equals_the_brute_force_minimum() {
    let mut next = uniform(31);
    for case in 0..60 {
        let (nx, ny) = (10 + (next() * 50.0) as usize, 10 + (next() * 50.0) as usize);
        let res = 0.02 + next() * 0.2;
        let density = [0.002, 0.02, 0.2][case % 3];
        let class: Vec<u8> = (0..nx * ny)
            .map(|_| if next() < density { OCCUPIED } else { FREE })
            .collect();
        let f = FreeSpace::new(nx, ny, res, [0.0; 2], 0.0, class).unwrap();
        for k in 0..40 {
            let p = if k % 2 == 0 {
                f.pixel_centre((next() * nx as f64) as usize, (next() * ny as f64) as usize)
            } else {
                [next() * f.width(), next() * f.height()]
            };
            let (got, want) = (f.clearance(p), brute_clearance(&f, p));
            assert!(
                (got - want).abs() <= 1e-12 * (1.0 + want),
                "case {case}: {p:?}: {got} against {want}"
            );
        }
    }
}
