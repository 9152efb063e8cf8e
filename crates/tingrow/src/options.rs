//! The options of a run: the algorithm and the duplicate policy, with their names (the one
//! list the CLI and Python also use), and the run options the pipeline reads.

use std::fmt;
use std::str::FromStr;

use crate::control::{Control, NoControl};

/// Which algorithm builds the triangulation. All four give the same (perturbed-Delaunay)
/// triangle set; they differ in speed and in the paper's counters.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Algorithm {
    /// The production engine: priority-point growth with an adaptive grid index (default).
    #[default]
    Growth,
    /// The paper's Algorithm A: nearest-neighbour start edge, brute-force third point, duplicate
    /// triangles found by searching the triangle list.
    PaperA,
    /// The paper's Algorithm B: hull start edge and the §2.1 reverse-edge rule.
    PaperB,
    /// The paper's Algorithm C: B plus priority points and closed-point removal.
    PaperC,
}

impl Algorithm {
    /// All algorithms, production engine first.
    pub const ALL: [Algorithm; 4] = [
        Algorithm::Growth,
        Algorithm::PaperA,
        Algorithm::PaperB,
        Algorithm::PaperC,
    ];

    /// The names of [`Algorithm::ALL`], in the same order (the one list the CLI and Python
    /// accept).
    pub const NAMES: [&'static str; 4] = ["growth", "paper-a", "paper-b", "paper-c"];

    /// The name used by the CLI and Python: `growth`, `paper-a`, `paper-b`, `paper-c`.
    pub fn name(self) -> &'static str {
        Algorithm::NAMES[self as usize]
    }
}

impl fmt::Display for Algorithm {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Error of parsing a name that is not one of the allowed values.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UnknownName {
    /// The name given.
    pub given: String,
    /// The allowed names.
    pub allowed: &'static [&'static str],
}

impl fmt::Display for UnknownName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "unknown value '{}' (expected one of: {})",
            self.given,
            self.allowed.join(", ")
        )
    }
}

impl std::error::Error for UnknownName {}

impl UnknownName {
    /// The one value of `all` whose `name` is `given`, else the error listing `allowed` (the
    /// `FromStr` of every named choice: algorithms, duplicate policies, crossings, methods,
    /// engines).
    pub(crate) fn parse<T: Copy>(
        all: &[T],
        name: impl Fn(T) -> &'static str,
        allowed: &'static [&'static str],
        given: &str,
    ) -> Result<T, UnknownName> {
        all.iter()
            .copied()
            .find(|&v| name(v) == given)
            .ok_or_else(|| UnknownName {
                given: given.to_string(),
                allowed,
            })
    }
}

impl FromStr for Algorithm {
    type Err = UnknownName;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        UnknownName::parse(&Algorithm::ALL, Algorithm::name, &Algorithm::NAMES, s)
    }
}

/// Which input index represents a set of points with identical (x, y).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Duplicates {
    /// The smallest input index (default).
    #[default]
    First,
    /// The largest input index.
    Last,
    /// The point with the highest z (ties: the smallest index). Needs z.
    Highest,
    /// The point with the lowest z (ties: the smallest index). Needs z.
    Lowest,
}

impl Duplicates {
    /// All policies.
    pub const ALL: [Duplicates; 4] = [
        Duplicates::First,
        Duplicates::Last,
        Duplicates::Highest,
        Duplicates::Lowest,
    ];

    /// The names of [`Duplicates::ALL`], in the same order (the one list the CLI and Python
    /// accept).
    pub const NAMES: [&'static str; 4] = ["first", "last", "highest", "lowest"];

    /// The name used by the CLI and Python: `first`, `last`, `highest`, `lowest`.
    pub fn name(self) -> &'static str {
        Duplicates::NAMES[self as usize]
    }

    /// True if the policy compares z.
    pub fn needs_z(self) -> bool {
        matches!(self, Duplicates::Highest | Duplicates::Lowest)
    }

    /// The point a run of `len ≥ 1` exact duplicates keeps, as its offset in the run (the run
    /// in input order): the first, the last, or the first with the highest (lowest) z, where
    /// `z(k)` is the z of the run's `k`-th point (read only by the z policies). The one rule,
    /// for the in-memory pipeline and the streaming engine alike.
    pub fn representative(self, len: usize, z: impl Fn(usize) -> f64) -> usize {
        match self {
            Duplicates::First => 0,
            Duplicates::Last => len - 1,
            Duplicates::Highest | Duplicates::Lowest => {
                let mut best = 0;
                for k in 1..len {
                    let (zk, zb) = (z(k), z(best));
                    let better = if self == Duplicates::Highest {
                        zk > zb
                    } else {
                        zk < zb
                    };
                    if better {
                        best = k;
                    }
                }
                best
            }
        }
    }
}

impl fmt::Display for Duplicates {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Duplicates {
    type Err = UnknownName;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        UnknownName::parse(&Duplicates::ALL, Duplicates::name, &Duplicates::NAMES, s)
    }
}

/// What to do with constraint segments that cross (their open interiors meet in one point
/// that is not an input point on both).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Crossings {
    /// Refuse them: [`Error::ConstraintsCross`](crate::Error::ConstraintsCross) names both
    /// (default).
    #[default]
    Error,
    /// Split both at their crossing, rounded to the nearest double and added as a new vertex
    /// (the one place coordinates are constructed; see
    /// [`Triangulation::added_points`](crate::Triangulation::added_points)).
    Split,
}

impl Crossings {
    /// All choices, the default first.
    pub const ALL: [Crossings; 2] = [Crossings::Error, Crossings::Split];

    /// The names of [`Crossings::ALL`], in the same order (the one list the CLI and Python
    /// accept).
    pub const NAMES: [&'static str; 2] = ["error", "split"];

    /// The name used by the CLI and Python: `error`, `split`.
    pub fn name(self) -> &'static str {
        Crossings::NAMES[self as usize]
    }
}

impl fmt::Display for Crossings {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Crossings {
    type Err = UnknownName;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        UnknownName::parse(&Crossings::ALL, Crossings::name, &Crossings::NAMES, s)
    }
}

/// The options of one run, as the builder collects them and the pipeline reads them.
#[derive(Clone, Copy)]
pub(crate) struct RunOptions<'c> {
    pub algorithm: Algorithm,
    pub duplicates: Duplicates,
    /// Threads asked for (`0`: all cores for large inputs; see [`crate::PARALLEL_MIN_POINTS`]).
    pub threads: usize,
    /// Tiles per thread of the multi-core engine.
    pub tiles_per_thread: usize,
    /// Halo of the multi-core engine's tiles, in mean point spacings.
    pub halo: f64,
    pub control: &'c dyn Control,
    /// Constraint segments (input index pairs), inserted after growth ([`crate::constrain`]).
    pub constraints: &'c [[u32; 2]],
    /// What crossing constraint segments do.
    pub crossings: Crossings,
}

impl Default for RunOptions<'_> {
    fn default() -> Self {
        RunOptions {
            algorithm: Algorithm::Growth,
            duplicates: Duplicates::First,
            threads: 1,
            tiles_per_thread: 16,
            halo: 6.0,
            control: &NoControl,
            constraints: &[],
            crossings: Crossings::Error,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_in_the_order_of_all_and_parse_back() {
        for (a, name) in Algorithm::ALL.into_iter().zip(Algorithm::NAMES) {
            assert_eq!(a.name(), name);
            assert_eq!(name.parse::<Algorithm>(), Ok(a));
        }
        for (d, name) in Duplicates::ALL.into_iter().zip(Duplicates::NAMES) {
            assert_eq!(d.name(), name);
            assert_eq!(name.parse::<Duplicates>(), Ok(d));
        }
        for (c, name) in Crossings::ALL.into_iter().zip(Crossings::NAMES) {
            assert_eq!(c.name(), name);
            assert_eq!(name.parse::<Crossings>(), Ok(c));
        }
        for (m, name) in crate::Method::ALL.into_iter().zip(crate::Method::NAMES) {
            assert_eq!(m.name(), name);
            assert_eq!(name.parse::<crate::Method>(), Ok(m));
        }
        for (m, name) in crate::MadeBy::ALL.into_iter().zip(crate::MadeBy::NAMES) {
            assert_eq!(m.name(), name);
            assert_eq!(name.parse::<crate::MadeBy>(), Ok(m));
        }
        let e = "fifo".parse::<Algorithm>().unwrap_err();
        assert_eq!(e.allowed, &Algorithm::NAMES);
    }
}
