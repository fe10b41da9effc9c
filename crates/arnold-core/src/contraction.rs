//! The contraction transformation (paper Eqs. 13–20 as corrected in
//! docs/conventions.md#contraction): moves the start of a mapped trajectory onto a target point,
//! axis by axis, always shrinking towards one wall.

use crate::error::{Error, Result};
use crate::workplace::Workplace;

/// The contraction of one axis: the similarity `v ↦ anchor + factor · (v − anchor)` about its
/// fixed point `anchor`, with `factor ∈ [0, 1]`. [`AxisMap::new`] keeps a wall fixed;
/// [`AxisMap::at_most`] shrinks further about another fixed point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisMap {
    pub factor: f64,
    /// The point kept fixed: a wall (0 or the workplace length) for [`AxisMap::new`].
    pub anchor: f64,
}

impl AxisMap {
    /// The map that sends `s` to `e` on `[0, len]` (both inside), keeping the wall on the far side
    /// of `e` fixed. Degenerate cases: `s == e` is the identity; `e == 0 < s` collapses to 0;
    /// `s < e == len` collapses to `len`.
    pub fn new(s: f64, e: f64, len: f64) -> AxisMap {
        if s > e {
            AxisMap {
                factor: e / s,
                anchor: 0.0,
            }
        } else if s < e {
            AxisMap {
                factor: (len - e) / (len - s),
                anchor: len,
            }
        } else {
            AxisMap {
                factor: 1.0,
                anchor: 0.0,
            }
        }
    }

    /// The same map of `s` onto `e` with its factor at most `max_factor` (`max_factor >= 0`):
    /// `self` if its factor is already that small, else the similarity of factor `max_factor`
    /// that still sends `s` to `e`, whose fixed point is `(e − f s) / (1 − f)`. Every point of
    /// `[0, len]` still lands in `[0, len]`: `e + f (v − s)` lies between `e` and the image of
    /// `v` under `self`, and both are inside.
    pub fn at_most(self, s: f64, e: f64, max_factor: f64) -> AxisMap {
        debug_assert!(max_factor >= 0.0, "max_factor = {max_factor}");
        if self.factor <= max_factor {
            return self;
        }
        let f = max_factor;
        AxisMap {
            factor: f,
            anchor: (e - f * s) / (1.0 - f),
        }
    }

    #[inline(always)]
    pub fn apply(&self, v: f64, len: f64) -> f64 {
        let out = if self.anchor == 0.0 {
            self.factor * v
        } else {
            // For the anchor `len`, the same bits as `len − factor · (len − v)`.
            self.anchor + self.factor * (v - self.anchor)
        };
        // Rounding cannot take a point out of Ω.
        out.clamp(0.0, len)
    }
}

/// The result of a contraction: the path and the two axis factors (how much it shrank).
#[derive(Debug, Clone, PartialEq)]
pub struct Contracted {
    pub path: Vec<[f64; 2]>,
    pub factors: [f64; 2],
}

/// The two axis maps that send `start` onto `target`.
pub fn axis_maps(ws: &Workplace, start: [f64; 2], target: [f64; 2]) -> [AxisMap; 2] {
    [
        AxisMap::new(start[0], target[0], ws.width()),
        AxisMap::new(start[1], target[1], ws.height()),
    ]
}

/// [`axis_maps`] with each axis's factor at most `max_factors` (see [`AxisMap::at_most`]).
pub fn axis_maps_at_most(
    ws: &Workplace,
    start: [f64; 2],
    target: [f64; 2],
    max_factors: [f64; 2],
) -> [AxisMap; 2] {
    let [x, y] = axis_maps(ws, start, target);
    [
        x.at_most(start[0], target[0], max_factors[0]),
        y.at_most(start[1], target[1], max_factors[1]),
    ]
}

/// Contracts `path` (which must lie in Ω) so that its first point lands exactly on `target`.
pub fn contract(ws: &Workplace, path: &[[f64; 2]], target: [f64; 2]) -> Result<Contracted> {
    ws.check_inside("target", target)?;
    let first = *path
        .first()
        .ok_or_else(|| Error::invalid("path", "an empty path", "at least one point"))?;
    if let Some(i) = path.iter().position(|&p| !ws.contains(p)) {
        return Err(Error::invalid(
            "path",
            format!("point {i} = ({}, {})", path[i][0], path[i][1]),
            format!(
                "every point in [0, {}] x [0, {}] (compress it first)",
                ws.width(),
                ws.height()
            ),
        ));
    }
    let maps = axis_maps(ws, first, target);
    let mut out = Vec::with_capacity(path.len());
    contract_into(ws, path, target, &maps, &mut out);
    Ok(Contracted {
        path: out,
        factors: [maps[0].factor, maps[1].factor],
    })
}

/// Appends the contraction of `path` to `out` (no validation; `path` in Ω). The first point is set
/// to `target` exactly, so that joined sections meet without a rounding gap.
pub fn contract_into(
    ws: &Workplace,
    path: &[[f64; 2]],
    target: [f64; 2],
    maps: &[AxisMap; 2],
    out: &mut Vec<[f64; 2]>,
) {
    let (w, h) = (ws.width(), ws.height());
    out.extend(path.iter().enumerate().map(|(i, &p)| {
        if i == 0 {
            target
        } else {
            [maps[0].apply(p[0], w), maps[1].apply(p[1], h)]
        }
    }));
}
