//! # tingrow — exact, fast 2-D Delaunay triangulation by triangulation growth
//!
//! tingrow builds the Delaunay triangulation of a planar point set with the *priority-point
//! triangulation-growth* algorithm of You Lei, Tang Shouzheng and Song Xinyu, "Growth algorithm
//! centered on priority point for constructing the Delaunay triangulation", Journal of Image
//! and Graphics 21(1):60–68, 2016 (doi:10.11834/jig.20160108), made fast with an adaptive grid
//! index and made exact with Shewchuk's predicates and a symbolic perturbation.
//!
//! * **Exact.** Every geometric decision is an exact orientation or incircle sign
//!   ([`predicates`]); cocircular ties are broken by one symbolic perturbation, so every input
//!   with three non-collinear distinct points gets exactly one triangulation, whatever the
//!   input order. Coordinates from `1e-300` to `1e300` work (one exact power-of-two rescale).
//! * **Growth.** Triangles are made outward from a hull edge and never revisited; closed points
//!   leave the search index. A growth over part of the points can tell which of its triangles
//!   are final for the whole set ([`region`]), the basis of multi-core and out-of-core work.
//! * **Flat output**, Delaunator-style but counter-clockwise in y-up coordinates: see
//!   [`Triangulation`].
//!
//! ```
//! # fn main() -> Result<(), tingrow::Error> {
//! let points = [[0.0, 0.0], [4.0, 0.0], [0.0, 3.0], [4.0, 3.0], [2.0, 1.0]];
//! let tri = tingrow::triangulate(&points)?;
//! assert_eq!(tri.num_triangles(), 4);
//! for [a, b, c] in tri.triangle_iter() {
//!     // Every triangle is counter-clockwise.
//!     assert!(tingrow::predicates::orient2d(points[a as usize], points[b as usize], points[c as usize]) > 0.0);
//! }
//! assert!(tingrow::check_flat(&points, &tri.triangles).is_valid());
//! # Ok(()) }
//! ```
//!
//! The paper's own algorithms A, B and C are available for its experiment
//! ([`Algorithm::PaperA`], …); they produce the same triangles, slowly.

// No function of the core over 120 lines (the threshold is in clippy.toml).
#![warn(clippy::too_many_lines)]

mod builder;
mod check;
mod constrain;
mod contour;
mod control;
pub mod convex;
mod crossings;
mod error;
mod fallback;
mod finality;
mod geometry;
mod growth;
mod hull;
mod index;
mod input;
pub mod interpolate;
pub mod locate;
mod mesh;
mod options;
mod paper;
mod parallel;
mod pipeline;
pub mod predicates;
pub mod raster;
pub mod region;
mod stats;
mod triangulation;

pub use builder::{triangulate, TriangulationBuilder};
pub use check::{
    check, check_constrained, check_constrained_flat, check_flat, check_subset, CheckReport,
    Problem,
};
pub use contour::{contour_levels, contours, ContourLine};
pub use control::{Control, NoControl};
pub use crossings::{split_crossings, SplitSegments};
pub use error::{Error, Invariant};
pub use geometry::{circumcentre, Circumcentre};
pub use input::{PointSet, MAX_POINTS, MAX_SPREAD_BITS};
pub use interpolate::{Interpolator, Method};
pub use locate::{Location, Locator};
pub use mesh::NONE;
pub use options::{Algorithm, Crossings, Duplicates, UnknownName};
pub use pipeline::{WorkingMesh, PARALLEL_MIN_POINTS};
pub use raster::{GridError, RasterGrid, MAX_CELLS};
pub use stats::{
    ConstraintStats, MadeBy, ParallelStats, PhaseTimes, StatFieldError, StatRecord, StatValue,
    Stats,
};
pub use triangulation::Triangulation;
