//! The mirror-mapping baseline (paper Figs. 15–16, docs/conventions.md#mirror-mapping): the robot
//! follows its raw dynamics inside Ω and every step that would leave Ω is mirrored across the
//! boundary it crosses.

use crate::control::Control;
use crate::dynamics::{Flow, Robot};
use crate::error::{try_reserve, Error, Result};
use crate::simulate::check_state;
use crate::workplace::Workplace;

/// What the mirror acts on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MirrorMode {
    /// Only the position is mirrored; the heading keeps its value, so the robot tends to hug the
    /// wall (what the paper shows).
    Position,
    /// The direction of travel is mirrored too: the path is the raw path seen in the mirrors
    /// (a triangle-wave fold of each coordinate), so the robot turns back into Ω.
    Fold,
}

impl MirrorMode {
    pub fn parse(s: &str) -> Result<Self> {
        match s {
            "position" => Ok(MirrorMode::Position),
            "fold" => Ok(MirrorMode::Fold),
            _ => Err(Error::invalid(
                "mode",
                format!("{s:?}"),
                "one of \"position\", \"fold\"",
            )),
        }
    }

    pub fn as_str(self) -> &'static str {
        match self {
            MirrorMode::Position => "position",
            MirrorMode::Fold => "fold",
        }
    }
}

/// A mirror-mapped run.
#[derive(Debug, Clone, PartialEq)]
pub struct MirrorRun {
    /// Positions, `iterations + 1` rows, all in Ω.
    pub path: Vec<[f64; 2]>,
    /// Iteration (path row) at which each reflection happened, in order; one entry per mirroring.
    pub reflection_steps: Vec<usize>,
    /// Where each reflection met the boundary (`m_cross` of Fig. 15).
    pub reflection_points: Vec<[f64; 2]>,
}

/// Mirrors `v` into `[0, len]` (repeatedly, for steps longer than the workplace); calls `hit` with
/// the wall crossed each time, as a value of the unmirrored `v`: walls `0, -len, -2 len, …` below
/// Ω, `len, 2 len, …` above it.
#[inline]
fn mirror_axis(v: f64, len: f64, mut hit: impl FnMut(f64)) -> f64 {
    let (mut m, mut hits) = (v, 0.0);
    loop {
        if m < 0.0 {
            m = -m;
        } else if m > len {
            m = 2.0 * len - m;
        } else {
            return m;
        }
        // `0.0 - x` rather than `-x`: the first wall below is +0, not -0.
        hit(if v < 0.0 {
            0.0 - hits * len
        } else {
            (hits + 1.0) * len
        });
        hits += 1.0;
    }
}

/// Folds `v` into `[0, len]` as seen in mirrors at 0 and `len`.
#[inline]
pub fn fold_axis(v: f64, len: f64) -> f64 {
    let m = v.rem_euclid(2.0 * len);
    if m > len {
        2.0 * len - m
    } else {
        m
    }
}

/// Folds every point of `path` into Ω as seen in mirrors at the walls (specular reflection).
pub fn fold(ws: &Workplace, path: &[[f64; 2]]) -> Vec<[f64; 2]> {
    path.iter()
        .map(|p| [fold_axis(p[0], ws.width()), fold_axis(p[1], ws.height())])
        .collect()
}

/// The index of the mirror sheet holding `v` (changes by one at every wall crossing).
#[inline]
fn sheet(v: f64, len: f64) -> i128 {
    // (Saturating for |v / len| beyond 2^127; the reflection bound refuses such steps anyway.)
    (v / len).floor() as i128
}

/// Default of the most reflections one run may record (24 bytes each, like the limit on points).
pub const DEFAULT_MAX_REFLECTIONS: usize = 50_000_000;

/// Runs the robot from `start` for at most `n` iterations, stopping early once
/// `until_reflections` reflections have happened (if given). See [`mirror_mapping_with`].
pub fn mirror_mapping<F: Flow>(
    ws: &Workplace,
    robot: &Robot<F>,
    start: [f64; 2],
    n: usize,
    mode: MirrorMode,
    until_reflections: Option<usize>,
) -> Result<MirrorRun> {
    mirror_mapping_with(
        ws,
        robot,
        start,
        n,
        mode,
        until_reflections,
        DEFAULT_MAX_REFLECTIONS,
        &Control::new(),
    )
}

/// [`mirror_mapping`] with a bound on the reflections recorded: a run that would record more than
/// `max_reflections` (a robot whose step is long against the workplace reflects many times per
/// step) is [`Error::TooLarge`], found before the records are made. A state that stops being
/// finite is [`Error::NonFinite`]; `control` is polled every
/// [`CHECK_EVERY`](crate::control::CHECK_EVERY) steps.
#[allow(clippy::too_many_arguments)]
pub fn mirror_mapping_with<F: Flow>(
    ws: &Workplace,
    robot: &Robot<F>,
    start: [f64; 2],
    n: usize,
    mode: MirrorMode,
    until_reflections: Option<usize>,
    max_reflections: usize,
    control: &Control,
) -> Result<MirrorRun> {
    ws.check_inside("start", start)?;
    let lens = [ws.width(), ws.height()];
    let mut s = robot.initial_state(start);
    let mut path = Vec::new();
    try_reserve(&mut path, n.saturating_add(1), "the mirror-mapped path")?;
    path.push(start);
    let mut steps = Vec::new();
    let mut points = Vec::new();
    // Refuses a step whose `count` reflections would pass the bound, before recording them.
    let room = |recorded: usize, count: f64| {
        let total = recorded as f64 + count;
        if total > max_reflections as f64 {
            Err(Error::TooLarge {
                what: "reflections (raise max_points)",
                requested: total.min(1e38) as u128,
                limit: max_reflections as u128,
            })
        } else {
            Ok(())
        }
    };
    // Fold mode integrates the raw path and shows it in the mirrors.
    let mut prev_raw = start;
    for i in 1..=n {
        if until_reflections.is_some_and(|r| steps.len() >= r) {
            break;
        }
        control.check_at(i)?;
        robot.advance(&mut s);
        check_state(i, &s)?;
        let raw = [s[3], s[4]];
        let prev = *path.last().expect("non-empty");
        let shown = match mode {
            MirrorMode::Position => {
                room(
                    steps.len(),
                    (0..2).map(|k| mirror_count(raw[k], lens[k])).sum(),
                )?;
                let mut out = raw;
                for k in 0..2 {
                    out[k] = mirror_axis(raw[k], lens[k], |wall| {
                        steps.push(i);
                        // Within one step the mirrored motion is the fold of the raw segment, so
                        // the crossing is found on that segment and then folded; otherwise a step
                        // past a corner would report a point outside Ω.
                        let c = crossing(prev, raw, k, wall);
                        points.push([fold_axis(c[0], lens[0]), fold_axis(c[1], lens[1])]);
                    });
                }
                s[3] = out[0];
                s[4] = out[1];
                out
            }
            MirrorMode::Fold => {
                let sheets = |k: usize| (sheet(prev_raw[k], lens[k]), sheet(raw[k], lens[k]));
                room(
                    steps.len(),
                    (0..2)
                        .map(|k| {
                            let (a, b) = sheets(k);
                            (b - a).abs() as f64
                        })
                        .sum(),
                )?;
                for k in 0..2 {
                    let (a, b) = sheets(k);
                    // Wall m sits at raw value m·len; crossing from sheet a to b passes walls
                    // a+1..=b going up, a..=b+1 going down, in that order.
                    let walls: Box<dyn Iterator<Item = i128>> = if b > a {
                        Box::new(a + 1..=b)
                    } else {
                        Box::new((b + 1..=a).rev())
                    };
                    for m in walls {
                        steps.push(i);
                        let c = crossing(prev_raw, raw, k, m as f64 * lens[k]);
                        points.push([fold_axis(c[0], lens[0]), fold_axis(c[1], lens[1])]);
                    }
                }
                prev_raw = raw;
                [fold_axis(raw[0], lens[0]), fold_axis(raw[1], lens[1])]
            }
        };
        path.push(shown);
    }
    Ok(MirrorRun {
        path,
        reflection_steps: steps,
        reflection_points: points,
    })
}

/// How many times [`mirror_axis`] mirrors `v` into `[0, len]` (an upper bound, in floating
/// point: `v` may be huge).
fn mirror_count(v: f64, len: f64) -> f64 {
    if v < 0.0 {
        (-v / len).ceil()
    } else if v > len {
        (v / len).ceil() - 1.0
    } else {
        0.0
    }
}

/// Where the segment `a → b` meets the line `axis == wall` (`b` is outside, `a` inside or on it).
fn crossing(a: [f64; 2], b: [f64; 2], axis: usize, wall: f64) -> [f64; 2] {
    let d = b[axis] - a[axis];
    let t = if d != 0.0 {
        ((wall - a[axis]) / d).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let mut p = [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
    p[axis] = wall;
    p
}
