//! # tingrow-io — point clouds in, TINs out
//!
//! Readers and writers for the [`tingrow`] Delaunay engine, kept out of the core so that the
//! core has no format dependencies.
//!
//! * **Points** ([`read_points`]): LAS and LAZ 1.0–1.4 (point formats 0–10, through the `las`
//!   crate with LASzip), delimited text (CSV, TXT, XYZ: delimiter and header detected, columns
//!   chosen by name or number), PLY (ASCII and binary). Corrupt or truncated files are errors,
//!   never panics; LAS points are checked against the header's count and bounding box.
//! * **Meshes** ([`write_mesh`], [`read_mesh`]): binary PLY with `double` coordinates, OBJ,
//!   OFF, GeoJSON (one counter-clockwise Polygon per triangle), Triangle's `.node`/`.ele`, and
//!   a triangle-index CSV, and the OGC GeoPackage (layer `tin` of PolygonZ features, R-tree
//!   index). Every output is written to a temporary file in the target folder
//!   and renamed when complete, so a failed run leaves no partial file.
//! * **Contours** ([`write_contours`]): [`tingrow::contours`] lines as a GeoPackage layer
//!   `contours` or GeoJSON LineStrings, with the attribute `elevation`.
//! * **Errors** ([`IoError`]): one line naming the file and the place (line number for text),
//!   with a stable [`IoErrorKind::name`].
//!
//! This crate never triangulates and never changes coordinates (beyond LAS's own scale and
//! offset); the CRS is carried as a label, not used.
//!
//! ```
//! use tingrow_io::{read_points, write_mesh, MeshRef, ReadOptions};
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! # let dir = tempfile::tempdir()?;
//! # let input = dir.path().join("ground.csv");
//! # std::fs::write(&input, "x y z\n0 0 1\n4 0 2\n0 3 3\n4 3 4\n2 1 5\n")?;
//! let cloud = read_points(&input, &ReadOptions::default())?;
//! let tin = tingrow::triangulate(&cloud.xy)?;
//! let mesh = MeshRef {
//!     xy: &cloud.xy,
//!     z: Some(&cloud.z),
//!     triangles: &tin.triangles,
//!     classification: None,
//!     intensity: None,
//!     crs: cloud.crs.as_ref(),
//! };
//! write_mesh(&dir.path().join("ground.ply"), None, &mesh)?;
//! # Ok(()) }
//! ```

mod breaklines;
mod classes;
mod crs;
mod error;
mod geojson;
mod geotiff;
mod gpkg;
mod index_csv;
mod las_format;
mod lines;
mod mesh;
mod node_ele;
mod obj;
mod off;
mod output;
mod ply;
mod points;
mod sources;
mod text;

pub use breaklines::{read_breaklines, Breaklines};
pub use classes::{class_code, class_name, CLASS_NAMES};
pub use crs::Crs;
pub use error::{shorten, IoError, IoErrorKind, Location, QUOTE_LIMIT};
pub use geotiff::{write_geotiff, RasterSpec, STRIP_BYTES};
pub use gpkg::{CONTOUR_LAYER, TIN_LAYER};
pub use lines::{write_contours, LineFormat};
pub use mesh::{
    is_mesh_file, read_mesh, write_mesh, write_mesh_with, write_mesh_with_edges, Mesh, MeshFormat,
    MeshRef, WrittenFiles,
};
pub use output::{check_output_path, is_stdout, write_file_atomically};
pub use points::{
    concatenate, point_extent, read_points, read_points_many, read_points_with, Column, PointCloud,
    PointExtent, PointFormat, ReadOptions, SourceInfo,
};
pub use sources::expand_inputs;

use std::path::Path;

/// Options of [`write_points`].
#[derive(Clone, Debug)]
#[non_exhaustive]
pub struct WritePointsOptions {
    /// The format, instead of the extension.
    pub format: Option<PointFormat>,
    /// LAS/LAZ coordinate resolution (default 0.001, i.e. millimetres in metre units).
    pub las_scale: f64,
}

impl Default for WritePointsOptions {
    fn default() -> Self {
        WritePointsOptions {
            format: None,
            las_scale: 0.001,
        }
    }
}

impl WritePointsOptions {
    /// Sets the format instead of detecting it from the extension.
    pub fn format(mut self, format: PointFormat) -> Self {
        self.format = Some(format);
        self
    }
    /// Sets the LAS/LAZ coordinate resolution.
    pub fn las_scale(mut self, scale: f64) -> Self {
        self.las_scale = scale;
        self
    }
}

/// Writes a point cloud: LAS/LAZ 1.4 point format 6 (with the CRS as WKT), CSV with full
/// precision, or binary PLY. LAS quantises coordinates to [`WritePointsOptions::las_scale`].
///
/// ```
/// use tingrow_io::{read_points, write_points, PointCloud, ReadOptions, WritePointsOptions};
/// # fn main() -> Result<(), tingrow_io::IoError> {
/// # let dir = tempfile::tempdir().unwrap();
/// let cloud = PointCloud::from_xyz(vec![[0.5, 1.25], [2.0, 3.0]], Some(vec![10.0, 11.5]));
/// let path = dir.path().join("points.laz");
/// write_points(&path, &cloud, &WritePointsOptions::default())?;
/// let back = read_points(&path, &ReadOptions::default())?;
/// assert_eq!(back.xy, cloud.xy);
/// # Ok(()) }
/// ```
pub fn write_points(
    path: &Path,
    cloud: &PointCloud,
    options: &WritePointsOptions,
) -> Result<(), IoError> {
    let format = options
        .format
        .or_else(|| PointFormat::from_path(path))
        .ok_or_else(|| points::unknown_extension(path, "las, laz, csv, ply"))?;
    match format {
        PointFormat::Las => las_format::write(path, cloud, false, options.las_scale),
        PointFormat::Laz => las_format::write(path, cloud, true, options.las_scale),
        PointFormat::Text => text::write_points(path, cloud),
        PointFormat::Ply => ply::write_points(path, cloud),
    }
}
