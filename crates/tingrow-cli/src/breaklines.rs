//! `--breaklines LINES...`: constraint lines (GeoJSON or GeoPackage LineStrings and Polygons)
//! joined to the points, for `triangulate`, `check`, `dem` and `contours`.
//!
//! The rule (also in `--help`): a breakline vertex at the same (x, y) as a point replaces it —
//! the line's z wins (every point at that (x, y) takes it, so every duplicate policy keeps
//! it); the other vertices are added after the points. A vertex without z (a 2-D line) keeps
//! the point's z where it meets a point, and elsewhere gets z interpolated linearly on the
//! Delaunay TIN of the points ([`tingrow_stream::linear_z`], the streaming engine's formula
//! too); outside the points' hull, the nearest point's z (up to a thousand such vertices). Added
//! vertices have class 0 ("created, never classified") and intensity 0.

use std::collections::HashMap;
use std::path::PathBuf;

use tingrow_io::PointCloud;

use crate::commands::triangulate::Build;
use crate::error::CliError;

/// Help text of the `--breaklines` option (one wording for every command).
pub const HELP: &str = "Breakline files (.geojson, .gpkg, .shp): LineStrings and Polygons (rings are closed) whose segments the TIN must contain (constrained Delaunay). Their vertices join the points; a vertex at the same (x, y) as a point replaces it (the line's z wins; 2-D lines take z from the points' TIN, linearly)";

/// Help text of the `--crossings` option.
pub const CROSSINGS_HELP: &str = "Breaklines that cross away from a vertex: `error` refuses them (constraints-cross), `split` splits both at the crossing rounded to the nearest double, added as a new vertex (z interpolated along both lines; an existing point at exactly those coordinates is reused)";

/// The added vertices of a triangulation with split crossings join the cloud (after every
/// other row, in their order, so the mesh's indices are rows): z from the triangulation (0
/// without z), class 0, intensity 0.
pub fn add_crossing_vertices(cloud: &mut PointCloud, tri: &tingrow::Triangulation) {
    for (i, &p) in tri.added_points.iter().enumerate() {
        cloud.xy.push(p);
        cloud.z.push(tri.added_z.get(i).copied().unwrap_or(0.0));
        if let Some(c) = cloud.classification.as_mut() {
            c.push(0);
        }
        if let Some(c) = cloud.intensity.as_mut() {
            c.push(0);
        }
    }
}

/// What joining the breaklines did.
#[derive(Debug, Default)]
pub struct Joined {
    /// Constraint segments, as point indices (rows of the cloud after joining).
    pub segments: Vec<[u32; 2]>,
    /// Lines read.
    pub lines: usize,
    /// Vertices added as new points.
    pub added: usize,
    /// Vertices that met a point (which took the line's z when it has one).
    pub replaced: usize,
}

/// Vertices without z outside the points' hull that get the nearest point's z (each costs a
/// scan of the points).
const MAX_OUTSIDE: usize = 1000;

fn key(p: [f64; 2]) -> (u64, u64) {
    ((p[0] + 0.0).to_bits(), (p[1] + 0.0).to_bits())
}

/// Reads the breakline files and joins their vertices to `cloud`.
pub fn join(paths: &[PathBuf], cloud: &mut PointCloud) -> Result<Joined, CliError> {
    let lines = tingrow_io::read_breaklines(paths)?;
    let mut at: HashMap<(u64, u64), u32> = lines
        .xyz
        .iter()
        .enumerate()
        .map(|(i, v)| (key([v[0], v[1]]), i as u32))
        .collect();
    // Breakline vertex -> point index.
    let mut point_of = vec![u32::MAX; lines.xyz.len()];
    let n = cloud.xy.len();
    for i in 0..n {
        if let Some(&v) = at.get(&key(cloud.xy[i])) {
            if point_of[v as usize] == u32::MAX {
                point_of[v as usize] = i as u32;
            }
            let z = lines.xyz[v as usize][2];
            if !z.is_nan() {
                cloud.z[i] = z;
            }
        }
    }
    at.clear();
    let replaced = point_of.iter().filter(|&&p| p != u32::MAX).count();
    let missing: Vec<usize> = (0..lines.xyz.len())
        .filter(|&v| point_of[v] == u32::MAX)
        .collect();
    if n + missing.len() > u32::MAX as usize {
        return Err(CliError::new("too many points with the breakline vertices"));
    }
    // z of new vertices without one: linear on the TIN of the points.
    let needs_z: Vec<[f64; 2]> = missing
        .iter()
        .filter(|&&v| lines.xyz[v][2].is_nan())
        .map(|&v| [lines.xyz[v][0], lines.xyz[v][1]])
        .collect();
    let mut interpolated: HashMap<(u64, u64), f64> = HashMap::new();
    if cloud.has_z && !needs_z.is_empty() {
        let tri = tingrow::triangulate(&cloud.xy)
            .map_err(|e| CliError::new(format!("breaklines without z: the points' TIN: {e}")))?;
        let locator = tingrow::Locator::new(&cloud.xy, &tri);
        let mut outside = 0usize;
        for q in needs_z {
            // Linear on the triangle holding q, by the one formula the streaming engine
            // uses too (independent of the triangle's rotation: the same bits).
            let mut z = match locator.locate(q) {
                Some(t) => {
                    let v = [0, 1, 2].map(|j| tri.triangles[3 * t as usize + j] as usize);
                    tingrow_stream::linear_z(v.map(|w| cloud.xy[w]), v.map(|w| cloud.z[w]), q)
                }
                None => f64::NAN,
            };
            if z.is_nan() {
                // Outside the hull (a line end on the boundary, rounded outwards): the
                // nearest point's z, by a scan; only for a few such vertices.
                outside += 1;
                if outside > MAX_OUTSIDE {
                    return Err(CliError::new(format!(
                        "--breaklines: more than {MAX_OUTSIDE} vertices without z lie outside the points' hull (give the lines z)"
                    )));
                }
                let d2 = |p: [f64; 2]| (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2);
                let nearest = (0..n).min_by(|&a, &b| d2(cloud.xy[a]).total_cmp(&d2(cloud.xy[b])));
                z = nearest.map_or(0.0, |i| cloud.z[i]);
            }
            interpolated.insert(key(q), z);
        }
    }
    for &v in &missing {
        let [x, y, z] = lines.xyz[v];
        let z = if z.is_nan() {
            interpolated.get(&key([x, y])).copied().unwrap_or(0.0)
        } else {
            z
        };
        point_of[v] = cloud.xy.len() as u32;
        cloud.xy.push([x, y]);
        cloud.z.push(z);
        if let Some(c) = cloud.classification.as_mut() {
            c.push(0);
        }
        if let Some(i) = cloud.intensity.as_mut() {
            i.push(0);
        }
    }
    let segments = lines
        .segments
        .iter()
        .map(|s| [point_of[s[0] as usize], point_of[s[1] as usize]])
        .collect();
    Ok(Joined {
        segments,
        lines: lines.lines,
        added: missing.len(),
        replaced,
    })
}

/// `--breaklines` of a command that builds a TIN: joins the lines to `cloud` and makes the
/// build constrained. A mesh INPUT is used as it is, so it cannot take breaklines.
pub fn apply(
    paths: &[PathBuf],
    cloud: &mut PointCloud,
    mesh_input: bool,
    label: &str,
    build: &mut Build,
) -> Result<Option<Joined>, CliError> {
    if paths.is_empty() {
        return Ok(None);
    }
    if mesh_input {
        return Err(CliError::new(format!(
            "{label}: --breaklines needs point files (a mesh INPUT is used as it is)"
        )));
    }
    let joined = join(paths, cloud)?;
    build.constraints = joined.segments.clone();
    Ok(Some(joined))
}

impl Joined {
    /// The summary's words: `3 breaklines (120 segments, 40 vertices added, 2 met points)`.
    pub fn describe(&self) -> String {
        format!(
            "{} breaklines ({} segments, {} vertices added, {} met points)",
            crate::context::thousands(self.lines as u64),
            crate::context::thousands(self.segments.len() as u64),
            crate::context::thousands(self.added as u64),
            crate::context::thousands(self.replaced as u64)
        )
    }

    /// The `--stats json` member.
    pub fn stats(&self) -> serde_json::Value {
        serde_json::json!({
            "lines": self.lines,
            "segments": self.segments.len(),
            "vertices_added": self.added,
            "vertices_met_points": self.replaced,
        })
    }
}
