//! The benchmark inputs and the two binary files shared with the engine processes.
//!
//! *Point file*: little-endian `u64` count, then `x, y` as `f64` pairs. *Mesh file* (written by
//! an engine process after its timed call): `u64` vertex count `V` (or [`INPUT_INDICES`] when
//! the triangles index the input array), `V` `f64` pairs, `u64` triangle count `T`, then `T`
//! triples of `u32` vertex indices, counter-clockwise in y-up coordinates.
//!
//! This module owns the input definitions (which generator, which size, which seed); it never
//! triangulates.

use std::fs;
use std::io::{BufWriter, Write};
use std::path::Path;

/// Vertex count marking a mesh whose triangles index the input points directly.
pub const INPUT_INDICES: u64 = u64::MAX;

/// One benchmark input.
#[derive(Clone, Debug)]
pub struct Input {
    /// Short name used in tables (`uniform 1M`, ...).
    pub name: String,
    /// How it is made, for the report.
    pub recipe: String,
    /// Whether it belongs to the uniform size series of the linear-cost table.
    pub uniform: bool,
    /// Point count.
    pub n: usize,
    /// How the points are made.
    source: Source,
}

#[derive(Clone, Debug)]
enum Source {
    Uniform(usize, u64),
    Clustered(usize, u64),
    Multiscale(usize, u64),
    Grid(usize),
    LidarTile(usize, u64),
    Csv(String),
    RotatedGrid(usize, f64),
    Circle(usize, u64),
    Family(&'static str, usize, u64),
}

impl Input {
    fn new(name: &str, recipe: &str, n: usize, source: Source) -> Input {
        let uniform = matches!(source, Source::Uniform(..));
        Input {
            name: name.into(),
            recipe: recipe.into(),
            uniform,
            n,
            source,
        }
    }

    /// Makes the points.
    pub fn points(&self, root: &Path) -> Result<Vec<[f64; 2]>, String> {
        Ok(match &self.source {
            Source::Uniform(n, s) => tingrow_gen::uniform(*n, *s),
            Source::Clustered(n, s) => tingrow_gen::clustered(*n, *s),
            Source::Multiscale(n, s) => tingrow_gen::multiscale(*n, *s),
            Source::Grid(side) => tingrow_gen::grid(*side, *side),
            Source::LidarTile(n, s) => tingrow_gen::lidar_tile(*n, *s),
            Source::Csv(rel) => read_xy_csv(&root.join(rel))?,
            Source::RotatedGrid(side, angle) => tingrow_gen::rotated_grid(*side, *side, *angle),
            Source::Circle(n, s) => tingrow_gen::circle(*n, *s),
            Source::Family(name, n, s) => {
                let generate =
                    tingrow_gen::shapes::family(name).ok_or_else(|| format!("no family {name}"))?;
                generate(*n, *s)
            }
        })
    }
}

/// Human-readable size: 100k, 1M, 4M, 39k.
pub fn size_label(n: usize) -> String {
    if n >= 1_000_000 && n % 1_000_000 == 0 {
        format!("{}M", n / 1_000_000)
    } else if n >= 1000 && n % 1000 == 0 {
        format!("{}k", n / 1000)
    } else {
        n.to_string()
    }
}

/// The real LiDAR sample shipped with the repository.
pub const LIDAR_SAMPLE: &str = "data/lidar_delft_small/small_xyz.csv";

/// The inputs of a shapes run (`--shapes N`): every family of [`tingrow_gen::shapes::FAMILIES`]
/// at `n` points, the hull-run families (points on one circle, the two rows) at
/// `min(n, hull_n)`; seed 1.
pub fn shape_inputs(n: usize, hull_n: usize) -> Vec<Input> {
    tingrow_gen::shapes::FAMILIES
        .iter()
        .map(|&(name, _, what)| {
            let hull_run = name == "circle" || name.starts_with("two-rows");
            let n = if hull_run { n.min(hull_n) } else { n };
            Input::new(
                &format!("{name} {}", size_label(n)),
                &format!("`shapes::family(\"{name}\")({n}, 1)`: {what}"),
                n,
                Source::Family(name, n, 1),
            )
        })
        .collect()
}

/// The inputs of a run. `quick` gives small versions of the same shapes.
pub fn inputs(quick: bool) -> Vec<Input> {
    let (small, mid, large, side) = if quick {
        (10_000, 40_000, 100_000, 100)
    } else {
        (100_000, 1_000_000, 4_000_000, 1000)
    };
    let (rot_side, circle_n) = if quick { (100, 1000) } else { (300, 10_000) };
    let u = |n: usize, seed: u64| {
        Input::new(
            &format!("uniform {}", size_label(n)),
            &format!("`uniform({n}, {seed})`: unit square"),
            n,
            Source::Uniform(n, seed),
        )
    };
    vec![
        u(small, 1),
        u(mid, 2),
        u(large, 3),
        Input::new(
            &format!("clustered {}", size_label(mid)),
            &format!("`clustered({mid}, 4)`: Gaussian clusters of 1000 points, σ = 0.01"),
            mid,
            Source::Clustered(mid, 4),
        ),
        Input::new(
            &format!("multi-scale {}", size_label(mid)),
            &format!(
                "`multiscale({mid}, 5)`: 60 clusters, σ from 1e-1 to 1e-6, 5% uniform background"
            ),
            mid,
            Source::Multiscale(mid, 5),
        ),
        Input::new(
            &format!("grid {side}×{side}"),
            &format!("`grid({side}, {side})`: exact integer grid, every square cocircular"),
            side * side,
            Source::Grid(side),
        ),
        Input::new(
            "LiDAR sample",
            "`data/lidar_delft_small/small_xyz.csv`: real airborne LiDAR (x, y of the fixture)",
            0,
            Source::Csv(LIDAR_SAMPLE.into()),
        ),
        Input::new(
            &format!("LiDAR-like tile {}", size_label(mid)),
            &format!(
                "`lidar_tile({mid}, 6)`: 1000 m tile, scan lines, mm-quantised at RD-New offsets"
            ),
            mid,
            Source::LidarTile(mid, 6),
        ),
        // Extra, small degenerate inputs (beyond the list of the core's targets), mainly for the
        // validity column: nearly cocircular quads and nearly cocircular everything.
        Input::new(
            &format!("rotated grid {rot_side}×{rot_side}"),
            &format!("`rotated_grid({rot_side}, {rot_side}, 0.3)`: grid rotated and rounded, quads nearly cocircular (extra)"),
            rot_side * rot_side,
            Source::RotatedGrid(rot_side, 0.3),
        ),
        Input::new(
            &format!("circle {}", size_label(circle_n)),
            &format!("`circle({circle_n}, 7)`: points on the unit circle, rounded, all nearly cocircular (extra)"),
            circle_n,
            Source::Circle(circle_n, 7),
        ),
    ]
}

/// Reads the `x,y[,...]` columns of a CSV file with a header line.
fn read_xy_csv(path: &Path) -> Result<Vec<[f64; 2]>, String> {
    let text =
        fs::read_to_string(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let mut lines = text.lines();
    let header = lines
        .next()
        .ok_or_else(|| format!("{}: empty file", path.display()))?;
    let cols: Vec<&str> = header.split(',').map(str::trim).collect();
    let (ix, iy) = match (
        cols.iter().position(|c| *c == "x"),
        cols.iter().position(|c| *c == "y"),
    ) {
        (Some(ix), Some(iy)) => (ix, iy),
        _ => {
            return Err(format!(
                "{}:1: header has no x and y columns",
                path.display()
            ))
        }
    };
    let mut pts = Vec::new();
    for (i, line) in lines.enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let f: Vec<&str> = line.split(',').collect();
        let get = |k: usize| -> Result<f64, String> {
            f.get(k)
                .and_then(|s| s.trim().parse::<f64>().ok())
                .ok_or_else(|| {
                    format!(
                        "{}:{}: column {} is not a number",
                        path.display(),
                        i + 2,
                        k + 1
                    )
                })
        };
        pts.push([get(ix)?, get(iy)?]);
    }
    Ok(pts)
}

/// Writes a point file.
pub fn write_points(path: &Path, pts: &[[f64; 2]]) -> std::io::Result<()> {
    let mut w = BufWriter::new(fs::File::create(path)?);
    w.write_all(&(pts.len() as u64).to_le_bytes())?;
    for p in pts {
        w.write_all(&p[0].to_le_bytes())?;
        w.write_all(&p[1].to_le_bytes())?;
    }
    w.flush()
}

/// Reads a point file, calling `push(x, y)` for each point (so the caller fills its own
/// point type without an intermediate copy).
pub fn read_points(path: &Path, mut push: impl FnMut(f64, f64)) -> Result<usize, String> {
    let bytes = fs::read(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    if bytes.len() < 8 {
        return Err(format!("{}: not a point file", path.display()));
    }
    let n = u64::from_le_bytes(bytes[..8].try_into().unwrap()) as usize;
    if bytes.len() != 8 + 16 * n {
        return Err(format!(
            "{}: {} bytes for {n} points",
            path.display(),
            bytes.len()
        ));
    }
    for c in bytes[8..].chunks_exact(16) {
        push(
            f64::from_le_bytes(c[..8].try_into().unwrap()),
            f64::from_le_bytes(c[8..].try_into().unwrap()),
        );
    }
    Ok(n)
}

/// A mesh read back from an engine process.
pub struct Mesh {
    /// The engine's own vertex table, or `None` when triangles index the input.
    pub vertices: Option<Vec<[f64; 2]>>,
    /// Counter-clockwise triangles.
    pub triangles: Vec<[u32; 3]>,
}

/// Writes a mesh file.
pub fn write_mesh(
    path: &Path,
    vertices: Option<&[[f64; 2]]>,
    triangles: impl ExactSizeIterator<Item = [u32; 3]>,
) -> std::io::Result<()> {
    let mut w = BufWriter::new(fs::File::create(path)?);
    match vertices {
        None => w.write_all(&INPUT_INDICES.to_le_bytes())?,
        Some(v) => {
            w.write_all(&(v.len() as u64).to_le_bytes())?;
            for p in v {
                w.write_all(&p[0].to_le_bytes())?;
                w.write_all(&p[1].to_le_bytes())?;
            }
        }
    }
    w.write_all(&(triangles.len() as u64).to_le_bytes())?;
    for t in triangles {
        for v in t {
            w.write_all(&v.to_le_bytes())?;
        }
    }
    w.flush()
}

/// Reads a mesh file.
pub fn read_mesh(path: &Path) -> Result<Mesh, String> {
    let bytes = fs::read(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let bad = || format!("{}: truncated mesh file", path.display());
    let u64_at = |o: usize| -> Result<u64, String> {
        bytes
            .get(o..o + 8)
            .map(|b| u64::from_le_bytes(b.try_into().unwrap()))
            .ok_or_else(bad)
    };
    let nv = u64_at(0)?;
    let mut o = 8;
    let vertices = if nv == INPUT_INDICES {
        None
    } else {
        let nv = nv as usize;
        let raw = bytes.get(o..o + 16 * nv).ok_or_else(bad)?;
        o += 16 * nv;
        Some(
            raw.chunks_exact(16)
                .map(|c| {
                    [
                        f64::from_le_bytes(c[..8].try_into().unwrap()),
                        f64::from_le_bytes(c[8..].try_into().unwrap()),
                    ]
                })
                .collect(),
        )
    };
    let nt = u64_at(o)? as usize;
    o += 8;
    let raw = bytes.get(o..o + 12 * nt).ok_or_else(bad)?;
    let u = |b: &[u8]| u32::from_le_bytes(b.try_into().unwrap());
    let triangles = raw
        .chunks_exact(12)
        .map(|c| [u(&c[..4]), u(&c[4..8]), u(&c[8..])])
        .collect();
    Ok(Mesh {
        vertices,
        triangles,
    })
}
