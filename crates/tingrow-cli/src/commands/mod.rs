//! One module per command; this one only lists them.

use clap::Subcommand;

use crate::context::Context;
use crate::error::CliResult;

pub mod check;
pub mod contours;
pub mod dem;
pub mod demo;
pub mod experiment;
pub mod generate;
pub mod info;
pub mod render;
pub mod stream;
pub mod triangulate;

/// The commands.
#[derive(Subcommand)]
pub enum Command {
    /// Triangulate a point cloud (LAS/LAZ, CSV/TXT/XYZ, PLY) into a TIN (PLY, OBJ, OFF, GeoJSON, Triangle, CSV).
    Triangulate(triangulate::Args),
    /// Write a DEM GeoTIFF (float32) interpolated from the TIN of a point cloud: linear, natural neighbour or nearest.
    Dem(dem::Args),
    /// Check with exact arithmetic that a mesh is the Delaunay triangulation of a point file.
    Check(check::Args),
    /// Contour lines of a TIN (from points, or a mesh as it is) to GeoPackage or GeoJSON.
    Contours(contours::Args),
    /// Render a TIN as a shaded relief picture (PNG or SVG) with legend and scale bar.
    Render(render::Args),
    /// Reproduce the paper's Table 1: algorithms A, B, C and the production engine, timed.
    Experiment(experiment::Args),
    /// Triangulate, validate and render the bundled real LiDAR sample (what `make demo` runs).
    Demo(demo::Args),
    /// Describe a point file (format, count, bounding box, classes, CRS) or, with --mesh, a mesh file.
    Info(info::Args),
    /// Write a synthetic point cloud (LAS/LAZ/CSV/PLY) for trying things out and benchmarks.
    Generate(generate::Args),
}

impl Command {
    pub fn run(&self, ctx: &Context) -> CliResult {
        match self {
            Command::Triangulate(a) => triangulate::run(ctx, a),
            Command::Dem(a) => dem::run(ctx, a),
            Command::Check(a) => check::run(ctx, a),
            Command::Contours(a) => contours::run(ctx, a),
            Command::Render(a) => render::run(ctx, a),
            Command::Experiment(a) => experiment::run(ctx, a),
            Command::Demo(a) => demo::run(ctx, a),
            Command::Generate(a) => generate::run(ctx, a),
            Command::Info(a) => info::run(ctx, a),
        }
    }
}
