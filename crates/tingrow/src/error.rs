//! The one error type of the crate.

use std::fmt;

use crate::Algorithm;

/// Why a triangulation could not be made. Every variant has a stable kebab-case name
/// ([`Error::kind`]) shared by the command-line tool and the Python package.
#[derive(Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Error {
    /// A coordinate (x, y, or z when given) is NaN or infinite.
    NonFinite {
        /// Index of the offending point in the input.
        index: usize,
    },
    /// Fewer than three distinct points.
    TooFewPoints {
        /// Number of distinct points after merging exact duplicates.
        distinct: usize,
    },
    /// All distinct points lie on one line: no triangle exists.
    AllCollinear {
        /// Number of distinct points.
        distinct: usize,
    },
    /// More points than 32-bit half-edge ids can address (see [`crate::MAX_POINTS`]).
    TooManyPoints {
        /// Number of points given (or distinct points, when the limit is hit after merging).
        count: usize,
        /// The limit.
        max: usize,
    },
    /// The coordinates span more binary orders of magnitude than one power-of-two rescaling can
    /// bring into the range where the exact predicates cannot underflow or overflow.
    CoordinateSpread {
        /// Bits between the highest and the lowest set bit over all coordinates.
        bits: u32,
        /// The largest supported spread ([`crate::MAX_SPREAD_BITS`]).
        max: u32,
    },
    /// A duplicate policy that compares z was chosen but no z values were given.
    MissingZ,
    /// The z array does not have one value per point.
    LengthMismatch {
        /// Number of points.
        points: usize,
        /// Number of z values.
        z: usize,
    },
    /// An algorithm would make more triangles than any triangulation of the points has
    /// (`2V − H − 2`); it stops here instead of running away. Like [`Error::Internal`] this
    /// is a bug in tingrow, not a property of the input (every valid input has exactly that
    /// many triangles); it is the one broken invariant that is caught while the run is going.
    TriangleLimit {
        /// The limit that would have been passed.
        limit: usize,
    },
    /// The caller's [`crate::Control`] asked to stop.
    Cancelled,
    /// The pool of worker threads for a multi-core run could not be started (the system
    /// refused the threads). Nothing about the input; a run with fewer threads may succeed.
    ThreadPool {
        /// Threads asked for.
        threads: usize,
    },
    /// An algorithm found one of its own invariants broken after or during its run: a bug in
    /// tingrow, never a property of the input. The run stops with this error instead of
    /// returning a mesh that is not the triangulation (see [`Invariant`] for what is checked
    /// and when). Please report it with the input.
    Internal {
        /// The algorithm that found it.
        algorithm: Algorithm,
        /// Which invariant is broken (point indices are input indices).
        invariant: Invariant,
    },
    /// A seed edge for region growth is not an edge of the Delaunay triangulation of the
    /// loaded points (or names a point that does not exist).
    InvalidSeed {
        /// First endpoint (input index).
        a: u32,
        /// Second endpoint (input index).
        b: u32,
    },
    /// A contour interval that is not a positive finite number (or a base that is not finite).
    InvalidInterval,
    /// More contour levels than the caller allows.
    TooManyLevels {
        /// Levels the interval would make.
        count: u64,
        /// The limit.
        max: u64,
    },
    /// A triangle refers to a point that does not exist.
    InvalidTriangle {
        /// The triangle (0-based).
        triangle: usize,
        /// The vertex index it gives.
        vertex: u32,
    },
    /// A constraint segment names a point that does not exist.
    ConstraintOutOfRange {
        /// Position of the segment in the constraint list (0-based).
        constraint: usize,
        /// The index it gives.
        index: u32,
        /// Number of input points.
        points: usize,
    },
    /// A constraint segment's endpoints are one point: the same index twice, or two exact
    /// duplicates merged into one vertex by the duplicate policy.
    ZeroLengthConstraint {
        /// Position of the segment in the constraint list (0-based).
        constraint: usize,
        /// First endpoint (input index).
        a: u32,
        /// Second endpoint (input index).
        b: u32,
    },
    /// Two constraint segments cross at a point that is not an input point (segments that
    /// meet at an input point are split there and are fine).
    ConstraintsCross {
        /// One segment, as its input index pair (the earlier one in the constraint list).
        first: [u32; 2],
        /// The other segment, as its input index pair.
        second: [u32; 2],
    },
}

impl Error {
    /// Stable machine-readable name of the error kind.
    pub fn kind(&self) -> &'static str {
        match self {
            Error::NonFinite { .. } => "non-finite",
            Error::TooFewPoints { .. } => "too-few-points",
            Error::AllCollinear { .. } => "all-collinear",
            Error::TooManyPoints { .. } => "too-many-points",
            Error::CoordinateSpread { .. } => "coordinate-spread",
            Error::MissingZ => "missing-z",
            Error::LengthMismatch { .. } => "length-mismatch",
            Error::TriangleLimit { .. } => "triangle-limit",
            Error::Cancelled => "cancelled",
            Error::ThreadPool { .. } => "thread-pool",
            Error::InvalidSeed { .. } => "invalid-seed",
            Error::Internal { .. } => "internal",
            Error::InvalidInterval => "invalid-interval",
            Error::TooManyLevels { .. } => "too-many-levels",
            Error::InvalidTriangle { .. } => "invalid-triangle",
            Error::ConstraintOutOfRange { .. } => "constraint-out-of-range",
            Error::ZeroLengthConstraint { .. } => "zero-length-constraint",
            Error::ConstraintsCross { .. } => "constraints-cross",
        }
    }
}

impl Error {
    /// The same error with every point index `i` of an [`Error::Internal`]'s invariant
    /// replaced by `map(i)` (engines report their own ids; the pipeline maps them to input
    /// indices).
    pub(crate) fn map_points(self, map: impl Fn(u32) -> u32) -> Error {
        match self {
            Error::Internal {
                algorithm,
                invariant,
            } => Error::Internal {
                algorithm,
                invariant: invariant.map_points(map),
            },
            e => e,
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::NonFinite { index } => {
                write!(f, "point {index} has a coordinate that is NaN or infinite")
            }
            Error::TooFewPoints { distinct } => write!(
                f,
                "a triangulation needs at least 3 distinct points, got {distinct}"
            ),
            Error::AllCollinear { distinct } => {
                write!(
                    f,
                    "all {distinct} distinct points lie on one line: there is no triangle"
                )
            }
            Error::TooManyPoints { count, max } => {
                write!(f, "{count} points is more than the supported {max}")
            }
            Error::CoordinateSpread { bits, max } => write!(
                f,
                "coordinates span {bits} binary orders of magnitude (at most {max} are supported \
                 exactly); round the input or split it"
            ),
            Error::MissingZ => write!(
                f,
                "the duplicate policy compares z but no z values were given"
            ),
            Error::LengthMismatch { points, z } => {
                write!(f, "{points} points but {z} z values")
            }
            Error::TriangleLimit { limit } => write!(
                f,
                "the algorithm would make more than {limit} triangles (the most any triangulation \
                 of these points has)"
            ),
            Error::Cancelled => write!(f, "cancelled"),
            Error::ThreadPool { threads } => write!(
                f,
                "could not start a pool of {threads} worker threads (the system refused them); \
                 try fewer threads"
            ),
            Error::Internal {
                algorithm,
                invariant,
            } => write!(
                f,
                "internal error in {algorithm}: {invariant} (a bug in tingrow, not in the input; \
                 please report it with the input)"
            ),
            Error::InvalidSeed { a, b } => {
                write!(
                    f,
                    "the seed edge {a} -> {b} is not a Delaunay edge of the loaded points"
                )
            }
            Error::InvalidInterval => write!(
                f,
                "the contour interval must be a positive finite number (and the base finite)"
            ),
            Error::TooManyLevels { count, max } => write!(
                f,
                "the interval makes {count} contour levels, more than the limit of {max}; use a larger interval"
            ),
            Error::InvalidTriangle { triangle, vertex } => write!(
                f,
                "triangle {triangle} refers to point {vertex}, which does not exist"
            ),
            Error::ConstraintOutOfRange {
                constraint,
                index,
                points,
            } => write!(
                f,
                "constraint {constraint} refers to point {index}, but there are only {points} points"
            ),
            Error::ZeroLengthConstraint { constraint, a, b } => {
                if a == b {
                    write!(f, "constraint {constraint} ({a} -> {b}) has zero length: both ends are point {a}")
                } else {
                    write!(
                        f,
                        "constraint {constraint} ({a} -> {b}) has zero length: points {a} and {b} are at the same location"
                    )
                }
            }
            Error::ConstraintsCross { first, second } => write!(
                f,
                "constraint {} -> {} crosses constraint {} -> {} (not at an input point)",
                first[0], first[1], second[0], second[1]
            ),
        }
    }
}

impl std::error::Error for Error {}

/// The invariants behind [`Error::Internal`]. Every algorithm's result is checked for the
/// structural ones (count, twins, every point used) on every run of the paper's algorithms and
/// for the count on every growth run; in builds with debug assertions or the `self-check`
/// feature (on in the test suite) every result also goes through the exact validator
/// ([`crate::check`]). Point indices are input indices.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Invariant {
    /// The run ended with fewer triangles than every triangulation of the points has.
    TooFewTriangles {
        /// Triangles made.
        made: usize,
        /// `2V − H − 2`.
        expected: usize,
    },
    /// The directed edge `a → b` belongs to two triangles.
    EdgeUsedTwice {
        /// First endpoint.
        a: u32,
        /// Second endpoint.
        b: u32,
    },
    /// A point is a vertex of no triangle.
    PointMissing {
        /// The point.
        point: u32,
    },
    /// Algorithm A's start edge (point and nearest neighbour) is not a Delaunay edge.
    StartEdge {
        /// First endpoint.
        a: u32,
        /// Second endpoint.
        b: u32,
    },
    /// An edge `a → b` that the growth expands (a queued edge, the first hull edge, or a seed
    /// edge) has no point on its left: impossible with exact predicates, as only hull edges have
    /// none and they are never expanded.
    NoThirdPoint {
        /// First endpoint.
        a: u32,
        /// Second endpoint.
        b: u32,
    },
    /// Inserting the constraint segment `a — b` (working ids mapped to input indices) found
    /// the mesh around it inconsistent (no triangle towards `b`, a crossed hull edge, or a
    /// cavity whose new triangles do not close up).
    ConstraintWalk {
        /// Start of the piece being inserted.
        a: u32,
        /// Its end.
        b: u32,
    },
    /// The exact validator rejected the result (builds with debug assertions).
    NotDelaunay {
        /// Number of problems the validator reported.
        problems: usize,
    },
}

impl Invariant {
    /// Stable machine-readable name (kebab-case), e.g. `"edge-used-twice"`.
    pub fn name(&self) -> &'static str {
        match self {
            Invariant::TooFewTriangles { .. } => "too-few-triangles",
            Invariant::EdgeUsedTwice { .. } => "edge-used-twice",
            Invariant::PointMissing { .. } => "point-missing",
            Invariant::StartEdge { .. } => "start-edge",
            Invariant::NoThirdPoint { .. } => "no-third-point",
            Invariant::ConstraintWalk { .. } => "constraint-walk",
            Invariant::NotDelaunay { .. } => "not-delaunay",
        }
    }

    /// The numeric fields, by name (for the Python exception's attributes).
    pub fn fields(&self) -> Vec<(&'static str, usize)> {
        match *self {
            Invariant::TooFewTriangles { made, expected } => {
                vec![("made", made), ("expected", expected)]
            }
            Invariant::EdgeUsedTwice { a, b }
            | Invariant::StartEdge { a, b }
            | Invariant::NoThirdPoint { a, b }
            | Invariant::ConstraintWalk { a, b } => vec![("a", a as usize), ("b", b as usize)],
            Invariant::PointMissing { point } => vec![("point", point as usize)],
            Invariant::NotDelaunay { problems } => vec![("problems", problems)],
        }
    }

    /// The same invariant with every point index `i` replaced by `map(i)`.
    pub(crate) fn map_points(self, map: impl Fn(u32) -> u32) -> Invariant {
        match self {
            Invariant::EdgeUsedTwice { a, b } => Invariant::EdgeUsedTwice {
                a: map(a),
                b: map(b),
            },
            Invariant::StartEdge { a, b } => Invariant::StartEdge {
                a: map(a),
                b: map(b),
            },
            Invariant::NoThirdPoint { a, b } => Invariant::NoThirdPoint {
                a: map(a),
                b: map(b),
            },
            Invariant::ConstraintWalk { a, b } => Invariant::ConstraintWalk {
                a: map(a),
                b: map(b),
            },
            Invariant::PointMissing { point } => Invariant::PointMissing { point: map(point) },
            other => other,
        }
    }
}

impl fmt::Display for Invariant {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Invariant::TooFewTriangles { made, expected } => write!(
                f,
                "it made {made} triangles, but every triangulation of these points has {expected}"
            ),
            Invariant::EdgeUsedTwice { a, b } => {
                write!(f, "the directed edge {a} -> {b} belongs to two triangles")
            }
            Invariant::PointMissing { point } => {
                write!(f, "point {point} is a vertex of no triangle")
            }
            Invariant::StartEdge { a, b } => {
                write!(f, "the start edge {a} -> {b} is not a Delaunay edge")
            }
            Invariant::NoThirdPoint { a, b } => write!(
                f,
                "the queued edge {a} -> {b} has no point on its left but is not a hull edge"
            ),
            Invariant::ConstraintWalk { a, b } => write!(
                f,
                "inserting the constraint piece {a} -> {b} found the mesh inconsistent"
            ),
            Invariant::NotDelaunay { problems } => write!(
                f,
                "the exact validator found {problems} problem(s) in the result"
            ),
        }
    }
}
