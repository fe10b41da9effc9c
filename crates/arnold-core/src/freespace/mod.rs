//! Real workplaces: the free space of an occupancy-grid map, a polygon with holes or an array, on
//! a pixel grid; the robot's radius (the free space eroded by it, exactly); the connected parts of
//! what remains; which coverage cells are free and reachable; and the per-segment collision
//! checker every planner is held to. `docs/maps.md` states the rules.
//!
//! Geometry here is in the map's *local* frame: the lower-left corner of pixel (0, 0) is (0, 0),
//! pixel `(ix, iy)` is the closed square `[ix·res, (ix+1)·res] × [iy·res, (iy+1)·res]`, row 0 is
//! the bottom (the ROS `OccupancyGrid` order). The map frame is the local frame shifted by
//! [`FreeSpace::origin`]; [`FreeSpace::to_local`] and [`FreeSpace::to_map`] convert.
//!
//! The one rule: a position `p` is *clear* when its distance to every occupied or unknown pixel
//! and to the outside of the map is greater than the robot radius `r` (so with `r = 0`, touching
//! an obstacle pixel is a collision), by more than [`TANGENCY`] (0.1 nm, so that exact tangencies
//! are collisions in any frame). A segment is clear when all of its points are. Every test of the
//! rule is made at the local image of the map point the user receives (`FreeSpace::image`), so a
//! planner's test and the checker's test of a point see the same bits.

mod cells;
mod collide;
pub mod edt;
pub mod raster;
pub mod ros;

use crate::error::{finite, within_limit, Error, Result};
use crate::footprint::{point_box, point_box_squared, segment_box, segment_box_gap_squared};
pub use cells::{cell_centre, coverage_curve_counted, CellStatus, MapWorkplace, Reach};
use collide::{open_rect_exit, rounded_box_entry};

/// Pixel classes.
pub const FREE: u8 = 0;
pub const OCCUPIED: u8 = 1;
pub const UNKNOWN: u8 = 2;

/// A distance up to `radius + TANGENCY` (metres) from an obstacle is a collision. Positions exactly `radius` from
/// an obstacle are common with round numbers (a pixel centre 3.5 pixels from a wall, a radius of
/// 3.5 pixels); the margin, far above the rounding of coordinates and far below any physical
/// length, makes such tangencies collisions whatever frame the coordinates were rounded in.
pub const TANGENCY: f64 = 1e-10;

/// Default largest map accepted, in pixels (4000 x 4000); larger maps are refused from their size
/// (an image by its header) before anything is allocated. A parameter where maps are made.
pub const MAX_PIXELS: u128 = 16_000_000;

/// The free space of a map for a robot of radius `radius`.
#[derive(Debug, Clone)]
pub struct FreeSpace {
    nx: usize,
    ny: usize,
    res: f64,
    origin: [f64; 2],
    radius: f64,
    class: Vec<u8>,
    /// Squared distance (pixels²) from each pixel centre to the nearest obstacle pixel centre,
    /// the ring outside the map counted as obstacles.
    dist2: Vec<u32>,
    /// Component (4-connected, 1-based) of each pixel whose centre is clear; 0 if not clear.
    safe_label: Vec<u32>,
    /// Component (4-connected, 1-based) of each free pixel, ignoring the radius; 0 if not free.
    free_label: Vec<u32>,
}

/// Where a segment first becomes unclear.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    /// Fraction of the segment at the first unclear point, in [0, 1].
    pub t: f64,
    /// The first unclear point (local frame).
    pub point: [f64; 2],
    /// What it comes too close to: [`OCCUPIED`], [`UNKNOWN`], or [`BORDER`] for the map's edge.
    pub kind: u8,
    /// The pixel `(ix, iy)` it comes too close to (`None` for the edge).
    pub pixel: Option<(usize, usize)>,
}

/// `Hit::kind` of the map's edge.
pub const BORDER: u8 = 3;

/// The least `s >= 0` with `s² >= v` (0 for `v <= 0`).
fn ceil_sqrt(v: i64) -> i64 {
    if v <= 0 {
        return 0;
    }
    let mut s = (v as f64).sqrt() as i64;
    while s * s < v {
        s += 1;
    }
    while s > 0 && (s - 1) * (s - 1) >= v {
        s -= 1;
    }
    s
}

/// Floods the 4-connected components of the pixels with `member[i]`, labels 1, 2, … in scan order.
fn label_components(nx: usize, ny: usize, member: &[bool]) -> Vec<u32> {
    let mut label = vec![0u32; nx * ny];
    let mut next = 0u32;
    let mut stack = Vec::new();
    for s in 0..nx * ny {
        if !member[s] || label[s] != 0 {
            continue;
        }
        next += 1;
        label[s] = next;
        stack.push(s);
        while let Some(i) = stack.pop() {
            let (ix, iy) = (i % nx, i / nx);
            let mut push = |j: usize| {
                if member[j] && label[j] == 0 {
                    label[j] = next;
                    stack.push(j);
                }
            };
            if ix > 0 {
                push(i - 1);
            }
            if ix + 1 < nx {
                push(i + 1);
            }
            if iy > 0 {
                push(i - nx);
            }
            if iy + 1 < ny {
                push(i + nx);
            }
        }
    }
    label
}

impl FreeSpace {
    /// Builds the free space of `class` (row-major `(ny, nx)`, row 0 at the bottom, values
    /// [`FREE`], [`OCCUPIED`], [`UNKNOWN`]) for pixels of side `resolution` metres whose lower-left
    /// corner is `origin` in the map frame, and a robot of radius `radius` (≥ 0).
    pub fn new(
        nx: usize,
        ny: usize,
        resolution: f64,
        origin: [f64; 2],
        radius: f64,
        class: Vec<u8>,
    ) -> Result<Self> {
        crate::error::positive("resolution", resolution)?;
        finite("origin[0]", origin[0])?;
        finite("origin[1]", origin[1])?;
        if !(radius.is_finite() && radius >= 0.0) {
            return Err(Error::invalid(
                "robot_radius",
                radius,
                "a finite number >= 0",
            ));
        }
        if nx == 0 || ny == 0 {
            return Err(Error::invalid(
                "map shape",
                format!("({ny}, {nx})"),
                "at least one pixel",
            ));
        }
        within_limit(
            "pixels",
            nx as u128 * ny as u128,
            MAX_PIXELS.max(class.len() as u128),
        )?;
        if class.len() != nx * ny {
            return Err(Error::invalid(
                "map classes",
                format!("{} values", class.len()),
                format!("{} values (ny x nx = {ny} x {nx})", nx * ny),
            ));
        }
        if let Some(i) = class.iter().position(|&c| c > UNKNOWN) {
            return Err(Error::invalid(
                "map classes",
                format!("{} at index {i}", class[i]),
                "0 (free), 1 (occupied) or 2 (unknown)",
            ));
        }
        let (w, h) = (nx as f64 * resolution, ny as f64 * resolution);
        finite("map width", origin[0] + w)?;
        finite("map height", origin[1] + h)?;
        let obstacle: Vec<bool> = class.iter().map(|&c| c != FREE).collect();
        let dist2 = edt::squared_distances(nx, ny, &obstacle, true);
        let free: Vec<bool> = obstacle.iter().map(|&o| !o).collect();
        let free_label = label_components(nx, ny, &free);
        let mut fs = FreeSpace {
            nx,
            ny,
            res: resolution,
            origin,
            radius,
            class,
            dist2,
            safe_label: Vec::new(),
            free_label,
        };
        let safe: Vec<bool> = (0..nx * ny).map(|i| fs.centre_clear(i)).collect();
        fs.safe_label = label_components(nx, ny, &safe);
        Ok(fs)
    }

    /// Whether the centre of pixel `i` is clear. From a centre, the nearest obstacle pixel's
    /// square is between `res · (√d² − √2/2)` and `res · (√d² − 1/2)` away (`d` the centre
    /// distance of the transform, in pixels; the ring outside the map stands for the edge, whose
    /// distance is exactly the upper bound), so only a thin band needs the exact test.
    fn centre_clear(&self, i: usize) -> bool {
        if self.class[i] != FREE {
            return false;
        }
        let d2 = self.dist2[i];
        if d2 == u32::MAX {
            return true;
        }
        let d = (d2 as f64).sqrt();
        let r = self.reach() / self.res;
        if d - 0.5 <= r * (1.0 - 1e-12) - 1e-12 {
            false
        } else if d - std::f64::consts::FRAC_1_SQRT_2 > r * (1.0 + 1e-12) + 1e-12 {
            true
        } else {
            self.point_clear(self.pixel_centre(i % self.nx, i / self.nx))
        }
    }

    /// Pixels per row.
    pub fn nx(&self) -> usize {
        self.nx
    }
    /// Rows.
    pub fn ny(&self) -> usize {
        self.ny
    }
    /// Pixel side, metres.
    pub fn resolution(&self) -> f64 {
        self.res
    }
    /// Map-frame position of the lower-left corner of pixel (0, 0).
    pub fn origin(&self) -> [f64; 2] {
        self.origin
    }
    /// The robot radius the free space is eroded by.
    pub fn radius(&self) -> f64 {
        self.radius
    }
    /// The distance up to which an obstacle counts as hit: `radius + TANGENCY`.
    #[inline]
    fn reach(&self) -> f64 {
        self.radius + TANGENCY
    }
    /// Width of the map, metres (`nx · resolution`).
    pub fn width(&self) -> f64 {
        self.nx as f64 * self.res
    }
    /// Height of the map, metres.
    pub fn height(&self) -> f64 {
        self.ny as f64 * self.res
    }
    /// Pixel classes, row-major `(ny, nx)`, row 0 at the bottom.
    pub fn classes(&self) -> &[u8] {
        &self.class
    }
    /// Component labels of the pixels whose centre is clear (0: not clear).
    pub fn safe_labels(&self) -> &[u32] {
        &self.safe_label
    }
    /// Component labels of the free pixels, ignoring the radius (0: not free).
    pub fn free_labels(&self) -> &[u32] {
        &self.free_label
    }

    /// Map frame → local frame.
    #[inline]
    pub fn to_local(&self, p: [f64; 2]) -> [f64; 2] {
        [p[0] - self.origin[0], p[1] - self.origin[1]]
    }
    /// Local frame → map frame.
    #[inline]
    pub fn to_map(&self, p: [f64; 2]) -> [f64; 2] {
        [p[0] + self.origin[0], p[1] + self.origin[1]]
    }

    /// The pixel holding local point `p`, clamped to the grid (the far edges belong to the last
    /// pixel).
    #[inline]
    pub fn pixel_of(&self, p: [f64; 2]) -> (usize, usize) {
        let ix = ((p[0] / self.res).max(0.0) as usize).min(self.nx - 1);
        let iy = ((p[1] / self.res).max(0.0) as usize).min(self.ny - 1);
        (ix, iy)
    }

    /// Centre of pixel `(ix, iy)`, local frame.
    #[inline]
    pub fn pixel_centre(&self, ix: usize, iy: usize) -> [f64; 2] {
        [(ix as f64 + 0.5) * self.res, (iy as f64 + 0.5) * self.res]
    }

    #[inline]
    fn pixel_box(&self, ix: usize, iy: usize) -> [f64; 4] {
        let r = self.res;
        [
            ix as f64 * r,
            (ix + 1) as f64 * r,
            iy as f64 * r,
            (iy + 1) as f64 * r,
        ]
    }

    /// A lower bound of the distance from local point `p` (inside the map) to the obstacles:
    /// the distance between the centres of `p`'s pixel and the nearest obstacle pixel, less a
    /// pixel diagonal (half for `p` within its pixel, half for the obstacle point within its own).
    #[inline]
    fn clearance_lower_bound(&self, p: [f64; 2]) -> f64 {
        let (ix, iy) = self.pixel_of(p);
        let d2 = self.dist2[iy * self.nx + ix];
        if d2 == u32::MAX {
            return f64::INFINITY;
        }
        ((d2 as f64).sqrt() - std::f64::consts::SQRT_2) * self.res * (1.0 - 1e-12)
    }

    /// Exact distance from local point `p` to the obstacles and the outside of the map.
    pub fn clearance(&self, p: [f64; 2]) -> f64 {
        let (w, h) = (self.width(), self.height());
        let edge = p[0].min(w - p[0]).min(p[1]).min(h - p[1]);
        if edge.is_nan() || edge <= 0.0 {
            return 0.0;
        }
        // The nearest obstacle centre is at most this far from p's pixel centre; every obstacle
        // point nearer than `reach` lies in the box scanned below.
        let (ix, iy) = self.pixel_of(p);
        let d2 = self.dist2[iy * self.nx + ix];
        let reach = if d2 == u32::MAX {
            edge
        } else {
            edge.min(((d2 as f64).sqrt() + std::f64::consts::SQRT_2) * self.res)
        };
        let mut best = edge;
        // The root of an obstacle's distance is taken only where its square (cheap, to a few
        // ulps) could beat the best so far: the same minimum, far fewer roots.
        let mut measure = |bx: [f64; 4]| {
            if point_box_squared(p, bx) <= best * best * (1.0 + 1e-9) {
                best = best.min(point_box(p, bx));
            }
        };
        if d2 == u32::MAX {
            self.for_pixels_near(p, p, reach, |i, bx| {
                if self.class[i] != FREE {
                    measure(bx);
                }
                false
            });
            return best;
        }
        // The pixels whose centre is nearer p's pixel centre than the nearest obstacle centre
        // are free: each row of the box skips that run (the same obstacle pixels are measured,
        // so the same minimum; a ring of the box's width, not its area, is scanned).
        let span = |v: f64, n: usize| -> (usize, usize) {
            let first = (((v - reach) / self.res).floor().max(0.0) as usize).min(n - 1);
            let last = (((v + reach) / self.res).floor().max(0.0) as usize).min(n - 1);
            (first, last)
        };
        let ((x0, x1), (y0, y1)) = (span(p[0], self.nx), span(p[1], self.ny));
        for jy in y0..=y1 {
            let dy = jy as i64 - iy as i64;
            // |dx| < s: dx² + dy² < d², a free pixel.
            let s = ceil_sqrt(d2 as i64 - dy * dy);
            // The free run is [ix − s + 1, ix + s − 1]; what is left of [x0, x1] on each side.
            let (left_end, right_start) = if s > 0 {
                (
                    (ix as i64 - s).min(x1 as i64),
                    (ix as i64 + s).max(x0 as i64),
                )
            } else {
                (x1 as i64, x1 as i64 + 1)
            };
            let row = jy * self.nx;
            let left = x0 as i64..=left_end;
            let right = right_start..=x1 as i64;
            for jx in left.chain(right).map(|x| x as usize) {
                if self.class[row + jx] != FREE {
                    measure(self.pixel_box(jx, jy));
                }
            }
        }
        best
    }

    /// Calls `f(index, box)` for every pixel meeting the box around segment `a → b` grown by
    /// `r`, row by row; stops early when `f` returns true.
    fn for_pixels_near(
        &self,
        a: [f64; 2],
        b: [f64; 2],
        r: f64,
        mut f: impl FnMut(usize, [f64; 4]) -> bool,
    ) {
        let span = |lo: f64, hi: f64, n: usize| -> (usize, usize) {
            let first = (((lo - r) / self.res).floor().max(0.0) as usize).min(n - 1);
            let last = (((hi + r) / self.res).floor().max(0.0) as usize).min(n - 1);
            (first, last)
        };
        let (x0, x1) = span(a[0].min(b[0]), a[0].max(b[0]), self.nx);
        let (y0, y1) = span(a[1].min(b[1]), a[1].max(b[1]), self.ny);
        for iy in y0..=y1 {
            for ix in x0..=x1 {
                if f(iy * self.nx + ix, self.pixel_box(ix, iy)) {
                    return;
                }
            }
        }
    }

    /// The first obstacle pixel within the radius of the short segment `a → b`: the parameter
    /// along `a → b` where the segment first comes that close, and the pixel's index.
    fn piece_hit(&self, a: [f64; 2], b: [f64; 2], entry: bool) -> Option<(f64, usize)> {
        let (r, slack) = (self.reach(), self.disc_slack());
        let mut best: Option<(f64, usize)> = None;
        self.for_pixels_near(a, b, r, |i, bx| {
            // The gap to the segment's bounding box first (no roots): a pixel that far is not
            // within `r`, with a slack far above the rounding of the exact distance.
            if self.class[i] != FREE
                && segment_box_gap_squared(a, b, bx) <= (r + slack) * (r + slack)
                && segment_box(a, b, bx) <= r
            {
                if !entry {
                    best = Some((0.0, i));
                    return true;
                }
                let s = rounded_box_entry(a, b, bx, r);
                if best.is_none_or(|(t, j)| s < t || (s == t && i < j)) {
                    best = Some((s, i));
                }
            }
            false
        });
        best
    }

    /// Where the segment `a → b` (local frame) first comes within the robot radius of an
    /// obstacle pixel or the map's edge, or `None` if it is clear. Exact: every obstacle pixel
    /// near the segment is tested as a square; far from obstacles the segment is skipped in
    /// steps of the known clearance (sphere tracing on the distance transform).
    /// Tested at the [`FreeSpace::image`] of `a` and `b` (the hit is on the segment between
    /// the images).
    pub fn first_hit(&self, a: [f64; 2], b: [f64; 2]) -> Option<Hit> {
        self.trace(self.image(a), self.image(b), true)
    }

    /// [`FreeSpace::first_hit`]; without `entry` the first unclear pixel found stops the
    /// search and the hit's `t` is only a lower bound of the first unclear point (what a yes/no
    /// check needs).
    fn trace(&self, a: [f64; 2], b: [f64; 2], entry: bool) -> Option<Hit> {
        let r = self.reach();
        let (w, h) = (self.width(), self.height());
        let border = if a.iter().chain(&b).all(|v| v.is_finite()) {
            open_rect_exit(a, b, [r, r], [w - r, h - r])
        } else {
            Some(0.0)
        };
        let limit = border.unwrap_or(1.0);
        let d = [b[0] - a[0], b[1] - a[1]];
        let len = d[0].hypot(d[1]);
        // The far end is `b` itself (`a + 1·(b − a)` can round off `b`: a segment ending on the
        // boundary of the clear space would be tested an ulp inside it).
        let at = |s: f64| {
            if s >= 1.0 {
                b
            } else {
                [a[0] + s * d[0], a[1] + s * d[1]]
            }
        };
        let mut s = 0.0f64;
        let mut obstacle: Option<(f64, usize)> = None;
        if border != Some(0.0) {
            loop {
                let p = at(s);
                let free = self.clearance_lower_bound(p) - r;
                // Every point nearer p than `free` is clear.
                if free > 0.0 && free > (1.0 - s) * len {
                    break;
                }
                if free >= self.res {
                    s += free / len;
                } else {
                    let s1 = if len > 0.0 {
                        (s + self.res / len).min(1.0)
                    } else {
                        1.0
                    };
                    if let Some((u, i)) = self.piece_hit(p, at(s1), entry) {
                        obstacle = Some((s + u * (s1 - s), i));
                        break;
                    }
                    s = s1;
                }
                if s >= limit {
                    break;
                }
            }
        }
        let hit = match (border, obstacle) {
            (None, None) => return None,
            (Some(t), None) => (t, None),
            (None, Some((t, i))) => (t, Some(i)),
            (Some(tb), Some((t, i))) => {
                if t < tb {
                    (t, Some(i))
                } else {
                    (tb, None)
                }
            }
        };
        let (t, pix) = hit;
        let t = t.clamp(0.0, 1.0);
        Some(Hit {
            t,
            point: at(t),
            kind: pix.map_or(BORDER, |i| self.class[i]),
            pixel: pix.map(|i| (i % self.nx, i / self.nx)),
        })
    }

    /// The local point the strict rule is tested at for local point `p`: the local image of the
    /// map point a user receives for it, `to_local(to_map(p))`. Every planner computes in the
    /// local frame and every path reaches the user in the map frame (`p + origin`, rounded); the
    /// checker takes map points back to local (`q − origin`, rounded). Testing the image makes a
    /// planner's test and the checker's test of the same point see the same bits, so a point a
    /// planner accepted is clear for the checker whatever the origin (UTM origins of 10⁶ m round
    /// by more than [`TANGENCY`]).
    #[inline]
    pub fn image(&self, p: [f64; 2]) -> [f64; 2] {
        self.to_local(self.to_map(p))
    }

    /// Whether the segment `a → b` (local frame) is clear: the one strict predicate of the crate
    /// (every planner, approach, transit and the checker use it or [`FreeSpace::first_hit`], on
    /// the [`FreeSpace::image`] of their points). A segment is clear exactly when every point
    /// of it is more than `radius + TANGENCY` from every obstacle and the edge, so a segment
    /// ending on the boundary of the clear space is not clear, as that end point is not.
    #[inline]
    pub fn segment_clear(&self, a: [f64; 2], b: [f64; 2]) -> bool {
        self.trace(self.image(a), self.image(b), false).is_none()
    }

    /// A radius `ρ` around local point `p` inside which every segment is clear: every segment
    /// whose two ends are less than `ρ` from `p` passes [`FreeSpace::segment_clear`] (the disc is
    /// convex, and each of its points is more than `radius + TANGENCY` from the obstacles and the
    /// edge). A sufficient test, not the rule: `ρ` is the pixel lower bound of the clearance at
    /// the [`FreeSpace::image`] of `p`, less the reach and a slack ([`FreeSpace::disc_slack`])
    /// far above the rounding of images, so a segment it accepts is one the rule accepts with
    /// room to spare, and a planner that skips the exact test inside the disc makes the same
    /// choices bit for bit. `0` (or less) where `p` is not that clear.
    #[inline]
    pub fn clear_radius(&self, p: [f64; 2]) -> f64 {
        let q = self.image(p);
        let (w, h) = (self.width(), self.height());
        let edge = q[0].min(w - q[0]).min(q[1]).min(h - q[1]);
        if edge.is_nan() || edge <= 0.0 {
            // Outside the map, on its edge, or not finite.
            return 0.0;
        }
        self.clearance_lower_bound(q).min(edge) - self.reach() - self.disc_slack()
    }

    /// The slack of [`FreeSpace::clear_radius`]: 1 µm, and a further 10⁻¹² of the coordinates'
    /// magnitude (an image moves a point by a few ulps of the origin, 4 · 10⁻⁹ m at UTM size).
    #[inline]
    fn disc_slack(&self) -> f64 {
        1e-6 + 1e-12 * (self.origin[0].abs() + self.origin[1].abs() + self.width() + self.height())
    }

    /// Whether local point `p` is clear ([`FreeSpace::segment_clear`] of `p → p`).
    #[inline]
    pub fn point_clear(&self, p: [f64; 2]) -> bool {
        self.segment_clear(p, p)
    }

    /// Whether map point `q` is clear: the strict rule at `to_local(q)` (what the checker and
    /// `MapWorkplace.is_clear` test; for `q = to_map(p)` the same test as
    /// [`FreeSpace::point_clear`] of `p`).
    #[inline]
    pub fn map_point_clear(&self, q: [f64; 2]) -> bool {
        let p = self.to_local(q);
        self.trace(p, p, false).is_none()
    }

    /// [`FreeSpace::collisions`] of a map-frame path (hits in the local frame): the checker,
    /// testing `to_local` of each point the user holds.
    pub fn map_collisions(&self, path: &[[f64; 2]], first: bool) -> Vec<(usize, Hit)> {
        let local: Vec<[f64; 2]> = path.iter().map(|&q| self.to_local(q)).collect();
        self.scan(&local, first, false)
    }

    /// Every segment of `path` (local frame) that is not clear, with where it first becomes
    /// unclear: `(segment index, hit)`, segment `i` joining points `i` and `i + 1`. A path of one
    /// point is checked as the point (segment 0).
    pub fn collisions(&self, path: &[[f64; 2]]) -> Vec<(usize, Hit)> {
        self.scan(path, false, true)
    }

    /// The first segment of `path` that is not clear (see [`FreeSpace::collisions`]).
    pub fn first_collision(&self, path: &[[f64; 2]]) -> Option<(usize, Hit)> {
        self.scan(path, true, true).pop()
    }

    /// The hits of `path`'s segments, at the points' images (`image`) or as given.
    fn scan(&self, path: &[[f64; 2]], first: bool, image: bool) -> Vec<(usize, Hit)> {
        let hit = |a: [f64; 2], b: [f64; 2]| {
            if image {
                self.first_hit(a, b)
            } else {
                self.trace(a, b, true)
            }
        };
        let mut out = Vec::new();
        if path.len() == 1 {
            if let Some(h) = hit(path[0], path[0]) {
                out.push((0, h));
            }
            return out;
        }
        for (i, w) in path.windows(2).enumerate() {
            if let Some(h) = hit(w[0], w[1]) {
                out.push((i, h));
                if first {
                    break;
                }
            }
        }
        out
    }

    /// The component label (of [`FreeSpace::safe_labels`]) that local point `p` joins: `p` must be
    /// clear and joined by a clear segment to the centre of its own pixel or of one of its eight
    /// neighbours (tried in that order). `None` otherwise.
    pub fn attach(&self, p: [f64; 2]) -> Option<u32> {
        self.attach_pixel(p)
            .map(|(ix, iy)| self.safe_label[iy * self.nx + ix])
    }

    /// The pixel through which [`FreeSpace::attach`] joins `p` to the clear pixels.
    pub fn attach_pixel(&self, p: [f64; 2]) -> Option<(usize, usize)> {
        if !self.point_clear(p) {
            return None;
        }
        let (ix, iy) = self.pixel_of(p);
        const ORDER: [(isize, isize); 9] = [
            (0, 0),
            (-1, 0),
            (1, 0),
            (0, -1),
            (0, 1),
            (-1, -1),
            (1, -1),
            (-1, 1),
            (1, 1),
        ];
        ORDER.iter().find_map(|&(dx, dy)| {
            let (jx, jy) = (ix as isize + dx, iy as isize + dy);
            if jx < 0 || jy < 0 || jx >= self.nx as isize || jy >= self.ny as isize {
                return None;
            }
            let (jx, jy) = (jx as usize, jy as usize);
            let l = self.safe_label[jy * self.nx + jx];
            (l != 0 && self.segment_clear(p, self.pixel_centre(jx, jy))).then_some((jx, jy))
        })
    }
}

#[cfg(test)]
mod tests;
