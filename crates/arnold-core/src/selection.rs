//! How the planner picks the next candidate: the paper's nearest rule or the coverage-aware
//! greedy selection, with the greedy selection's settings and their defaults.

use crate::error::{count, count_usize, Error, Result};

/// What a greedy section is scored by.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Scoring {
    /// New cells per unit of path length.
    Length,
    /// New cells per iteration.
    Iterations,
    /// New cells per unit of `length + cost · iterations`: each iteration costs `cost` units of
    /// length on top of its own length (`cost = 0` is `Length`; large `cost` tends to `Iterations`).
    /// The default, with `cost = 0.05`.
    Mixed(f64),
}

impl Scoring {
    /// Parses `"length"`, `"iterations"` or `"mixed"` (with the iteration cost `cost`).
    pub fn parse(s: &str, cost: f64) -> Result<Self> {
        match s {
            "length" => Ok(Scoring::Length),
            "iterations" => Ok(Scoring::Iterations),
            "mixed" => {
                if cost.is_finite() && cost >= 0.0 {
                    Ok(Scoring::Mixed(cost))
                } else {
                    Err(Error::invalid(
                        "iteration_cost",
                        cost,
                        "a finite number >= 0",
                    ))
                }
            }
            _ => Err(Error::invalid(
                "scoring",
                format!("{s:?}"),
                "one of \"length\", \"iterations\", \"mixed\"",
            )),
        }
    }

    pub fn as_str(self) -> &'static str {
        match self {
            Scoring::Length => "length",
            Scoring::Iterations => "iterations",
            Scoring::Mixed(_) => "mixed",
        }
    }
}

/// Settings of the greedy selection.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GreedyOptions {
    /// How many of the nearest unused candidates are evaluated per section.
    pub k: usize,
    /// The shortest section kept when cutting, in iterations (a candidate with fewer iterations
    /// is kept whole).
    pub min_section: usize,
    pub scoring: Scoring,
    /// Whether a section may be cut short.
    pub cut: bool,
    /// When cutting, the longest section kept, in iterations: a candidate is evaluated (and
    /// integrated) over its first `max_section` iterations only (its Map still uses the bounds
    /// of its whole horizon, stored in the record). Without this limit the sections are short
    /// anyway (on an empty 80 x 80 workplace a median of 13 and a 99th percentile of 288
    /// iterations of candidates 100 to 800 long), so most of the evaluation's work went into
    /// iterations no section kept; the default 150 made that plan 2.2 times faster and 4.5 %
    /// shorter, and left the paper's mission and the shipped maps' plans unchanged
    /// (docs/planning-on-maps.md#speed).
    pub max_section: usize,
    /// A cut point must lie at least this far (length units) from every wall. An end on a wall
    /// would make the next contraction collapse that axis (`e == 0 < s` maps the whole trajectory
    /// onto the wall, docs/conventions.md#contraction), and the planner could stall there. (This
    /// plays the part of the nearest rule's `PlanOptions::avoid_walls` and `min_factor`, which the
    /// greedy selection does not use.)
    pub margin: f64,
    /// The largest length a unit of raw path may become in a section: each axis's contraction
    /// factor is lowered (about another fixed point, still sending the start onto the end) until
    /// the section is at most `max_scale` times its raw trajectory along that axis, so at
    /// `max_scale = 1` a section is the robot's own trajectory, shrunk where the contraction
    /// needs it but never stretched. The Map stretches a raw trajectory onto the whole
    /// workplace, and on a workplace much larger than the raw trajectories (the shipped maps)
    /// that makes the sections long, gently curved arcs that an observer extrapolates well
    /// (docs/planning-on-maps.md#scale). `None`: [`DEFAULT_MAP_MAX_SCALE`] on a map, no limit
    /// on a rectangle (the paper's Map and contraction; see [`GreedyOptions::max_scale_on`]).
    pub max_scale: Option<f64>,
}

/// Default of [`GreedyOptions::k`].
pub const DEFAULT_K: usize = 400;
/// Default of [`GreedyOptions::min_section`].
pub const DEFAULT_MIN_SECTION: usize = 10;
/// Default iteration cost of [`Scoring::Mixed`].
pub const DEFAULT_ITERATION_COST: f64 = 0.05;
/// Default of [`GreedyOptions::max_section`].
pub const DEFAULT_MAX_SECTION: usize = 150;
/// Default of [`GreedyOptions::margin`].
pub const DEFAULT_MARGIN: f64 = 0.5;
/// [`GreedyOptions::max_scale`] on a map when none is given: the robot's own scale. Measured
/// on the five shipped maps (5 starts each, before the approaches): the adversary's hit rate
/// over the sweep's, median over all their starts, 0.60 at `max_scale` 4 and 0.42 at 1, lengths to
/// 99 % of 1.07–1.34 and 1.04–1.13 times the sweep's (docs/planning-on-maps.md#scale).
pub const DEFAULT_MAP_MAX_SCALE: f64 = 1.0;

impl Default for GreedyOptions {
    fn default() -> Self {
        GreedyOptions {
            k: DEFAULT_K,
            min_section: DEFAULT_MIN_SECTION,
            scoring: Scoring::Mixed(DEFAULT_ITERATION_COST),
            cut: true,
            max_section: DEFAULT_MAX_SECTION,
            margin: DEFAULT_MARGIN,
            max_scale: None,
        }
    }
}

impl GreedyOptions {
    /// How many iterations of a candidate of horizon `n` are evaluated: `n` when not cutting,
    /// else at most `max_section`.
    pub fn window(&self, n: usize) -> usize {
        if self.cut {
            n.min(self.max_section)
        } else {
            n
        }
    }

    /// The scale limit in force: [`GreedyOptions::max_scale`], or its default for a map
    /// (`on_map`) or a rectangle; infinite means none.
    pub fn max_scale_on(&self, on_map: bool) -> f64 {
        match self.max_scale {
            Some(s) => s,
            None if on_map => DEFAULT_MAP_MAX_SCALE,
            None => f64::INFINITY,
        }
    }

    /// Validated options from an outside caller (signed counts, so negatives get a clear message).
    /// `k` may exceed the number of candidates: every unused candidate is then evaluated.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        k: i64,
        min_section: i64,
        scoring: &str,
        iteration_cost: f64,
        cut: bool,
        max_section: i64,
        margin: f64,
        max_scale: Option<f64>,
    ) -> Result<Self> {
        let min_section = count("min_section", min_section, 1)?;
        let o = GreedyOptions {
            k: count("k", k, 1)?,
            min_section,
            scoring: Scoring::parse(scoring, iteration_cost)?,
            cut,
            max_section: count("max_section", max_section, min_section)?,
            margin,
            max_scale,
        };
        o.validate()?;
        Ok(o)
    }

    pub fn validate(&self) -> Result<()> {
        count_usize("k", self.k, 1)?;
        count_usize("min_section", self.min_section, 1)?;
        count_usize("max_section", self.max_section, self.min_section)?;
        if !(self.margin.is_finite() && self.margin >= 0.0) {
            return Err(Error::invalid(
                "margin",
                self.margin,
                "a finite number >= 0",
            ));
        }
        if let Some(m) = self.max_scale.filter(|m| m.is_nan() || *m <= 0.0) {
            return Err(Error::invalid(
                "max_scale",
                m,
                "a number > 0 (inf: no limit), or none for the default",
            ));
        }
        Ok(())
    }
}

/// How the planner picks the next candidate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Selection {
    /// The paper's rule: the unused candidate whose mapped start is nearest the end, appended whole.
    Nearest,
    /// Coverage-aware: see the module documentation.
    Greedy(GreedyOptions),
}

impl Selection {
    /// Parses `"nearest"` or `"greedy"` (with `greedy`), validated.
    pub fn parse(name: &str, greedy: GreedyOptions) -> Result<Self> {
        let s = match name {
            "nearest" => Selection::Nearest,
            "greedy" => Selection::Greedy(greedy),
            _ => {
                return Err(Error::invalid(
                    "selection",
                    format!("{name:?}"),
                    "one of \"nearest\", \"greedy\"",
                ))
            }
        };
        s.validate()?;
        Ok(s)
    }

    pub fn validate(&self) -> Result<()> {
        match self {
            Selection::Nearest => Ok(()),
            Selection::Greedy(g) => g.validate(),
        }
    }

    pub fn as_str(&self) -> &'static str {
        match self {
            Selection::Nearest => "nearest",
            Selection::Greedy(_) => "greedy",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn options_are_validated() {
        assert!(Scoring::parse("mixed", -1.0).is_err());
        assert!(Scoring::parse("area", 0.0).is_err());
        assert_eq!(Scoring::parse("mixed", 0.5).unwrap(), Scoring::Mixed(0.5));
        let bad = [
            GreedyOptions {
                k: 0,
                ..GreedyOptions::default()
            },
            GreedyOptions {
                min_section: 0,
                ..GreedyOptions::default()
            },
            GreedyOptions {
                margin: f64::NAN,
                ..GreedyOptions::default()
            },
            GreedyOptions {
                max_scale: Some(0.0),
                ..GreedyOptions::default()
            },
            GreedyOptions {
                max_scale: Some(-1.0),
                ..GreedyOptions::default()
            },
            GreedyOptions {
                max_scale: Some(f64::NAN),
                ..GreedyOptions::default()
            },
        ];
        for o in bad {
            assert!(Selection::parse("greedy", o).is_err());
            assert!(Selection::parse("nearest", o).is_ok());
        }
        assert!(Selection::parse("best", GreedyOptions::default()).is_err());
    }
}
