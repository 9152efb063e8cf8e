//! Contour lines out: the formats that hold LineStrings with an `elevation` attribute
//! (GeoPackage layer `contours`, GeoJSON). This module dispatches; the encodings live in
//! `gpkg` and `geojson`.

use std::path::Path;

use tingrow::ContourLine;

use crate::crs::Crs;
use crate::error::IoError;
use crate::points::unknown_extension;
use crate::{geojson, gpkg};

/// A format for contour lines.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum LineFormat {
    /// OGC GeoPackage, layer `contours` (`.gpkg`).
    GeoPackage,
    /// GeoJSON FeatureCollection of LineStrings (`.geojson`, `.json`).
    GeoJson,
}

impl LineFormat {
    /// The name used on the command line: `gpkg`, `geojson`.
    pub fn name(self) -> &'static str {
        match self {
            LineFormat::GeoPackage => "gpkg",
            LineFormat::GeoJson => "geojson",
        }
    }

    /// Parses a name (`gpkg`, `geopackage`, `geojson`, `json`).
    pub fn from_name(name: &str) -> Option<LineFormat> {
        match name.to_ascii_lowercase().as_str() {
            "gpkg" | "geopackage" => Some(LineFormat::GeoPackage),
            "geojson" | "json" => Some(LineFormat::GeoJson),
            _ => None,
        }
    }

    /// The format a file name's extension stands for.
    pub fn from_path(path: &Path) -> Option<LineFormat> {
        path.extension()
            .and_then(|e| e.to_str())
            .and_then(LineFormat::from_name)
    }
}

/// Writes contour lines: one LineString feature per line (a closed line repeats its first
/// point) with the attribute `elevation`, in the layer `contours` of a GeoPackage or as a
/// GeoJSON FeatureCollection (`-` is standard output for GeoJSON). Written under a temporary
/// name and renamed when complete.
///
/// ```
/// # fn main() -> Result<(), Box<dyn std::error::Error>> {
/// # let dir = tempfile::tempdir()?;
/// let xy = [[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]];
/// let z = [0.0, 2.0, 2.0, 0.0];
/// let lines = tingrow::contours(&xy, &z, &[0, 1, 2, 0, 2, 3], &[1.0])?;
/// tingrow_io::write_contours(&dir.path().join("contours.gpkg"), None, &lines, None)?;
/// # Ok(()) }
/// ```
pub fn write_contours(
    path: &Path,
    format: Option<LineFormat>,
    lines: &[ContourLine],
    crs: Option<&Crs>,
) -> Result<(), IoError> {
    let format = format
        .or_else(|| LineFormat::from_path(path))
        .ok_or_else(|| unknown_extension(path, "gpkg, geojson"))?;
    match format {
        LineFormat::GeoPackage => gpkg::write_contours(path, lines, crs),
        LineFormat::GeoJson => geojson::write_lines(path, lines, crs),
    }
}
