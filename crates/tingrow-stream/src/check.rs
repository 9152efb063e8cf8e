//! The streaming validator: is a mesh (one binary PLY, or a folder of tiles with `tiles.json`)
//! the Delaunay triangulation of the points of some files, checked exactly in bounded memory?
//!
//! It shares no code with the engines (only `robust`'s `orient2d`/`incircle` through
//! `tingrow::predicates`, the bucketing of the inputs, and the streamed hull of `hull`). The
//! mesh is taken as coordinate triples, so tiles meet through their vertices' coordinates.
//!
//! 1. The input points are bucketed into chunk files (as for streaming); the hull of the whole
//!    set is kept on the way.
//! 2. Each triangle is read once: it must be counter-clockwise (exact `orient2d > 0`); its
//!    three vertices go to the vertex bucket of their chunk and its three directed edges, with
//!    the opposite vertex, to the edge bucket of the chunk of the edge's lexicographically
//!    smaller endpoint.
//! 3. Chunk by chunk: the distinct input points must be exactly the mesh vertices; the edges,
//!    sorted by their endpoints, come in runs: a run of two must be the two directions of the
//!    edge, and the opposite vertex of one must be outside the other's circumcircle under the
//!    perturbation of `tingrow::predicates` (restated here: local Delaunay); a run of one must
//!    be an edge of the hull of the whole set, counter-clockwise; longer runs are errors.
//! 4. The triangle count must be `2V − H − 2` and the boundary edges `H`.
//!
//! Locally Delaunay everywhere, edges paired in opposite directions, the boundary the convex
//! hull, the count right and every point a vertex: the mesh is the (perturbed) Delaunay
//! triangulation.
//!
//! **Memory**: one chunk's points, vertices and edges at a time (about
//! [`CHECK_BYTES_PER_POINT`] a point of the chunk: chunks are sized from the limit), the
//! bucket buffers (a quarter of the limit), the hull, and while reading a mesh file its
//! vertices' coordinates (16 bytes each) when they fit half the limit, else read back from a
//! temporary file by position (the operating system's page cache then holds them).

use std::fs::File;
use std::io::{BufRead, BufReader, Read, Write};
use std::path::{Path, PathBuf};

use tingrow::predicates::{incircle, lex_less, orient2d};
use tingrow::Control;
use tingrow_io::{IoError, IoErrorKind, ReadOptions};

use crate::bucket::{bucket, estimate, read_chunk};
use crate::grid::Grid;
use crate::hull::{key, Key};
use crate::StreamError;

/// Bytes a point of a chunk costs while its chunk is checked: its record (40), about six
/// vertex entries (16 each) and six half-edge records (48 each), sorting space.
pub const CHECK_BYTES_PER_POINT: u64 = 512;

/// The verdict.
#[derive(Clone, Debug, Default)]
#[non_exhaustive]
pub struct StreamCheck {
    /// The first problems found (at most 20), and how many there are.
    pub problems: Vec<String>,
    pub problem_count: u64,
    pub triangles: u64,
    /// Distinct input points, hull vertices, interior edges checked.
    pub points: u64,
    pub hull: u64,
    pub interior_edges: u64,
    /// Points a chunk holds at most, and the memory bound that gives.
    pub largest_chunk: u64,
    pub memory_bound_bytes: u64,
}

impl StreamCheck {
    /// True if no problem was found.
    pub fn is_valid(&self) -> bool {
        self.problem_count == 0
    }

    fn problem(&mut self, text: impl FnOnce() -> String) {
        self.problem_count += 1;
        if self.problems.len() < 20 {
            self.problems.push(text());
        }
    }
}

/// Is `d` inside the circle through the CCW triangle `(a, b, c)`, under the perturbation that
/// lifts the lexicographically largest point: an exact tie is decided by the coefficient of
/// the largest point's lifted coordinate (`∂I/∂w_a = orient(b, c, d)`, `∂I/∂w_b =
/// −orient(a, c, d)`, `∂I/∂w_c = orient(a, b, d)`, `∂I/∂w_d = −orient(a, b, c)`), the next
/// largest when it vanishes.
fn in_circle(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> bool {
    let s = incircle(a, b, c, d);
    if s != 0.0 {
        return s > 0.0;
    }
    let sign = |v: f64| (v > 0.0) as i32 - (v < 0.0) as i32;
    let mut order = [(a, 0u8), (b, 1), (c, 2), (d, 3)];
    order.sort_by(|p, q| {
        if lex_less(q.0, p.0) {
            std::cmp::Ordering::Less
        } else if lex_less(p.0, q.0) {
            std::cmp::Ordering::Greater
        } else {
            std::cmp::Ordering::Equal
        }
    });
    for (_, which) in order {
        let k = match which {
            0 => sign(orient2d(b, c, d)),
            1 => -sign(orient2d(a, c, d)),
            2 => sign(orient2d(a, b, d)),
            _ => -sign(orient2d(a, b, c)),
        };
        if k != 0 {
            return k > 0;
        }
    }
    false
}

/// Per-chunk append buffers of fixed-size records, flushed together at a budget.
struct Appender {
    dir: PathBuf,
    bufs: Vec<Vec<u8>>,
    held: u64,
    budget: u64,
}

impl Appender {
    fn new(dir: PathBuf, chunks: usize, budget: u64) -> Result<Appender, StreamError> {
        std::fs::create_dir_all(&dir).map_err(|e| IoError::from_io(&dir, e))?;
        Ok(Appender {
            dir,
            bufs: vec![Vec::new(); chunks],
            held: 0,
            budget: budget.max(1 << 16),
        })
    }

    fn push(&mut self, id: usize, bytes: &[u8]) -> Result<(), StreamError> {
        self.bufs[id].extend_from_slice(bytes);
        self.held += bytes.len() as u64;
        if self.held >= self.budget {
            self.flush()?;
        }
        Ok(())
    }

    fn flush(&mut self) -> Result<(), StreamError> {
        for (id, buf) in self.bufs.iter_mut().enumerate() {
            if buf.is_empty() {
                continue;
            }
            let path = self.dir.join(format!("{id}.bin"));
            let mut f = std::fs::OpenOptions::new()
                .create(true)
                .append(true)
                .open(&path)
                .map_err(|e| IoError::from_io(&path, e))?;
            f.write_all(buf).map_err(|e| IoError::from_io(&path, e))?;
            *buf = Vec::new();
        }
        self.held = 0;
        Ok(())
    }

    fn read(&self, id: usize) -> Result<Vec<u8>, StreamError> {
        let path = self.dir.join(format!("{id}.bin"));
        match std::fs::read(&path) {
            Ok(b) => Ok(b),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(Vec::new()),
            Err(e) => Err(IoError::from_io(&path, e).into()),
        }
    }
}

fn corrupt(path: &Path, what: impl Into<String>) -> StreamError {
    IoError::new(IoErrorKind::Corrupt, path, what).into()
}

/// Size in bytes of a PLY scalar type.
fn type_size(t: &str) -> Option<usize> {
    Some(match t {
        "char" | "uchar" | "int8" | "uint8" => 1,
        "short" | "ushort" | "int16" | "uint16" => 2,
        "int" | "uint" | "float" | "int32" | "uint32" | "float32" => 4,
        "double" | "float64" => 8,
        _ => return None,
    })
}

/// Reads a binary little-endian PLY mesh as a stream of triangles (coordinates).
fn read_triangles(
    path: &Path,
    memory_limit: u64,
    temp: &Path,
    mut each: impl FnMut([[f64; 2]; 3]) -> Result<(), StreamError>,
) -> Result<u64, StreamError> {
    let file = File::open(path).map_err(|e| IoError::from_io(path, e))?;
    let mut r = BufReader::with_capacity(1 << 20, file);
    let mut line = String::new();
    let (mut nv, mut nf) = (0u64, 0u64);
    let mut props: Vec<(String, String)> = Vec::new();
    let mut face_types: Option<(String, String)> = None;
    let mut element = String::new();
    let mut binary = false;
    loop {
        line.clear();
        if r.read_line(&mut line)
            .map_err(|e| IoError::from_io(path, e))?
            == 0
        {
            return Err(corrupt(path, "the PLY header has no end_header"));
        }
        let w: Vec<&str> = line.split_whitespace().collect();
        match w.as_slice() {
            ["format", "binary_little_endian", _] => binary = true,
            ["element", name, n] => {
                element = name.to_string();
                let n: u64 = n.parse().map_err(|_| corrupt(path, "bad element count"))?;
                match *name {
                    "vertex" => nv = n,
                    "face" => nf = n,
                    _ => return Err(corrupt(path, format!("unexpected element {name}"))),
                }
            }
            ["property", "list", c, i, _] if element == "face" => {
                face_types = Some((c.to_string(), i.to_string()));
            }
            ["property", t, name] if element == "vertex" => {
                props.push((t.to_string(), name.to_string()));
            }
            ["end_header"] => break,
            _ => {}
        }
    }
    if !binary {
        return Err(IoError::new(
            IoErrorKind::Unsupported,
            path,
            "check --stream reads binary little-endian PLY meshes",
        )
        .into());
    }
    let mut stride = 0;
    let (mut ox, mut oy) = (None, None);
    for (t, name) in &props {
        let size = type_size(t).ok_or_else(|| corrupt(path, format!("unknown type {t}")))?;
        if name == "x" && t == "double" {
            ox = Some(stride);
        }
        if name == "y" && t == "double" {
            oy = Some(stride);
        }
        stride += size;
    }
    let (Some(ox), Some(oy)) = (ox, oy) else {
        return Err(corrupt(path, "the vertices need double x and y"));
    };
    let Some((count_t, index_t)) = face_types else {
        return Err(corrupt(path, "no face element"));
    };
    let (cs, is) = (
        type_size(&count_t).ok_or_else(|| corrupt(path, "bad list type"))?,
        type_size(&index_t).ok_or_else(|| corrupt(path, "bad index type"))?,
    );
    if cs != 1 || is != 4 {
        return Err(corrupt(path, "faces must be list uchar int"));
    }
    let truncated = |e: std::io::Error| -> StreamError {
        if e.kind() == std::io::ErrorKind::UnexpectedEof {
            IoError::new(IoErrorKind::Truncated, path, "the file ends early").into()
        } else {
            IoError::from_io(path, e).into()
        }
    };
    // The vertices: in memory when they fit half the limit, else in a file read by position.
    let in_memory = nv.saturating_mul(16) <= memory_limit / 2;
    let mut coords: Vec<[f64; 2]> = Vec::new();
    let spill = temp.join("mesh-vertices.bin");
    let mut spill_w = if in_memory {
        coords.reserve(nv as usize);
        None
    } else {
        Some(std::io::BufWriter::new(
            File::create(&spill).map_err(|e| IoError::from_io(&spill, e))?,
        ))
    };
    let mut rec = vec![0u8; stride];
    for _ in 0..nv {
        r.read_exact(&mut rec).map_err(truncated)?;
        let f = |o: usize| f64::from_le_bytes(rec[o..o + 8].try_into().expect("8 bytes"));
        let p = [f(ox), f(oy)];
        match &mut spill_w {
            None => coords.push(p),
            Some(w) => {
                w.write_all(&p[0].to_le_bytes())
                    .and_then(|_| w.write_all(&p[1].to_le_bytes()))
                    .map_err(|e| IoError::from_io(&spill, e))?;
            }
        }
    }
    let spill_r = match spill_w {
        None => None,
        Some(w) => {
            w.into_inner()
                .map_err(|e| IoError::from_io(&spill, e.into_error()))?;
            Some(File::open(&spill).map_err(|e| IoError::from_io(&spill, e))?)
        }
    };
    let vertex = |i: i32| -> Result<[f64; 2], StreamError> {
        if i < 0 || i as u64 >= nv {
            return Err(corrupt(path, format!("vertex index {i} out of range")));
        }
        match &spill_r {
            None => Ok(coords[i as usize]),
            Some(f) => {
                use std::os::unix::fs::FileExt;
                let mut b = [0u8; 16];
                f.read_exact_at(&mut b, i as u64 * 16)
                    .map_err(|e| IoError::from_io(&spill, e))?;
                let g = |k: usize| f64::from_le_bytes(b[k..k + 8].try_into().expect("8"));
                Ok([g(0), g(8)])
            }
        }
    };
    let mut face = [0u8; 13];
    for _ in 0..nf {
        r.read_exact(&mut face).map_err(truncated)?;
        if face[0] != 3 {
            return Err(corrupt(path, "a face that is not a triangle"));
        }
        let i = |k: usize| i32::from_le_bytes(face[1 + 4 * k..5 + 4 * k].try_into().expect("4"));
        each([vertex(i(0))?, vertex(i(1))?, vertex(i(2))?])?;
    }
    Ok(nf)
}

/// The mesh files of `mesh`: itself, or the tiles `tiles.json` lists in a folder.
fn mesh_files(mesh: &Path) -> Result<Vec<PathBuf>, StreamError> {
    if !mesh.is_dir() {
        return Ok(vec![mesh.to_path_buf()]);
    }
    let index = mesh.join("tiles.json");
    let text = std::fs::read_to_string(&index).map_err(|e| IoError::from_io(&index, e))?;
    let v: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| corrupt(&index, e.to_string()))?;
    let tiles = v["tiles"]
        .as_array()
        .ok_or_else(|| corrupt(&index, "no tiles list"))?;
    tiles
        .iter()
        .map(|t| {
            t["file"]
                .as_str()
                .map(|f| mesh.join(f))
                .ok_or_else(|| corrupt(&index, "a tile without a file"))
        })
        .collect()
}

/// Checks `mesh` against the points of `inputs`. See the module documentation.
pub fn check<P: AsRef<Path>>(
    inputs: &[P],
    read: &ReadOptions,
    mesh: &Path,
    temp_dir: Option<&Path>,
    memory_limit: u64,
    control: &dyn Control,
) -> Result<StreamCheck, StreamError> {
    let paths = tingrow_io::expand_inputs(inputs)?;
    let files = mesh_files(mesh)?;
    let (extent, n) = estimate(&paths, read, control)?;
    let per_chunk = (memory_limit / 2 / CHECK_BYTES_PER_POINT).max(1024) as usize;
    let grid = Grid::new(extent, n, per_chunk, 1, None);
    let temp = match temp_dir {
        Some(d) => tempfile::Builder::new()
            .prefix("tingrow-check-")
            .tempdir_in(d),
        None => tempfile::Builder::new().prefix("tingrow-check-").tempdir(),
    }
    .map_err(|e| IoError::from_io(temp_dir.unwrap_or(&std::env::temp_dir()), e))?;
    let pdir = temp.path().join("points");
    std::fs::create_dir(&pdir).map_err(|e| IoError::from_io(&pdir, e))?;
    let b = bucket(
        &paths,
        0,
        read,
        &grid,
        &pdir,
        memory_limit / 4,
        None,
        control,
    )?;
    let hull = b.hull.neighbours();
    let mut out = StreamCheck {
        hull: hull.len() as u64,
        ..StreamCheck::default()
    };
    let mut verts = Appender::new(temp.path().join("v"), grid.chunks(), memory_limit / 8)?;
    let mut edges = Appender::new(temp.path().join("e"), grid.chunks(), memory_limit / 8)?;
    for f in &files {
        let mut bad = 0u64;
        let tri = read_triangles(f, memory_limit, temp.path(), |t| {
            if orient2d(t[0], t[1], t[2]) <= 0.0 {
                bad += 1;
            }
            for k in 0..3 {
                let (p, q, r) = (t[k], t[(k + 1) % 3], t[(k + 2) % 3]);
                let (cx, cy) = grid.chunk_of(p);
                verts.push(grid.chunk_id(cx, cy), &key_bytes(p))?;
                let low = if lex_less(q, p) { q } else { p };
                let (cx, cy) = grid.chunk_of(low);
                let mut e = [0u8; 48];
                for (j, v) in [p[0], p[1], q[0], q[1], r[0], r[1]].iter().enumerate() {
                    e[8 * j..8 * j + 8].copy_from_slice(&v.to_le_bytes());
                }
                edges.push(grid.chunk_id(cx, cy), &e)?;
            }
            Ok(())
        })?;
        out.triangles += tri;
        if bad > 0 {
            out.problem(|| format!("{}: {bad} triangles are not counter-clockwise", f.display()));
            out.problem_count += bad - 1;
        }
        if !control.keep_going(0, 1) {
            return Err(tingrow::Error::Cancelled.into());
        }
    }
    verts.flush()?;
    edges.flush()?;
    let mut boundary = 0u64;
    for id in 0..grid.chunks() {
        let mut recs = Vec::new();
        read_chunk(&pdir, id, &mut recs)?;
        out.largest_chunk = out.largest_chunk.max(recs.len() as u64);
        let mut points: Vec<Key> = recs.iter().map(|r| key(r.xy)).collect();
        drop(recs);
        points.sort_unstable();
        points.dedup();
        out.points += points.len() as u64;
        let vb = verts.read(id)?;
        let mut vs: Vec<Key> = vb
            .chunks_exact(16)
            .map(|c| {
                let g = |k: usize| f64::from_le_bytes(c[k..k + 8].try_into().expect("8"));
                key([g(0), g(8)])
            })
            .collect();
        drop(vb);
        vs.sort_unstable();
        vs.dedup();
        if vs != points {
            let missing = points
                .iter()
                .filter(|k| vs.binary_search(k).is_err())
                .count();
            let extra = vs
                .iter()
                .filter(|k| points.binary_search(k).is_err())
                .count();
            out.problem(|| {
                format!("{missing} points are not mesh vertices and {extra} mesh vertices are not points (chunk {id})")
            });
        }
        let eb = edges.read(id)?;
        let mut es: Vec<[[f64; 2]; 3]> = eb
            .chunks_exact(48)
            .map(|c| {
                let g = |k: usize| f64::from_le_bytes(c[8 * k..8 * k + 8].try_into().expect("8"));
                [[g(0), g(1)], [g(2), g(3)], [g(4), g(5)]]
            })
            .collect();
        drop(eb);
        let undirected = |e: &[[f64; 2]; 3]| {
            let (p, q) = (key(e[0]), key(e[1]));
            (p.min(q), p.max(q))
        };
        es.sort_unstable_by_key(undirected);
        let mut s = 0;
        while s < es.len() {
            let u = undirected(&es[s]);
            let mut e = s + 1;
            while e < es.len() && undirected(&es[e]) == u {
                e += 1;
            }
            match &es[s..e] {
                [one] => {
                    boundary += 1;
                    let next = hull.get(&key(one[0])).map(|n| n.1);
                    if next != Some(key(one[1])) {
                        out.problem(|| {
                            format!(
                                "edge ({}, {}) - ({}, {}) has one triangle but is not a counter-clockwise hull edge",
                                one[0][0], one[0][1], one[1][0], one[1][1]
                            )
                        });
                    }
                }
                [a, b] => {
                    out.interior_edges += 1;
                    if key(a[0]) != key(b[1]) || key(a[1]) != key(b[0]) {
                        out.problem(|| {
                            format!(
                                "edge ({}, {}) - ({}, {}) is used twice in the same direction",
                                a[0][0], a[0][1], a[1][0], a[1][1]
                            )
                        });
                    } else if in_circle(a[0], a[1], a[2], b[2]) {
                        out.problem(|| {
                            format!(
                                "edge ({}, {}) - ({}, {}) is not locally Delaunay: ({}, {}) is inside the circle of its other triangle",
                                a[0][0], a[0][1], a[1][0], a[1][1], b[2][0], b[2][1]
                            )
                        });
                    }
                }
                run => {
                    let (p, q) = (run[0][0], run[0][1]);
                    let k = run.len();
                    out.problem(|| {
                        format!(
                            "edge ({}, {}) - ({}, {}) is in {k} triangles",
                            p[0], p[1], q[0], q[1]
                        )
                    });
                }
            }
            s = e;
        }
    }
    let want = (2 * out.points).saturating_sub(out.hull + 2);
    if out.triangles != want {
        let (t, v, h) = (out.triangles, out.points, out.hull);
        out.problem(|| format!("{t} triangles, but {v} points with {h} on the hull have {want}"));
    }
    if boundary != out.hull {
        let h = out.hull;
        out.problem(|| format!("{boundary} boundary edges, but the hull has {h}"));
    }
    out.memory_bound_bytes = out.largest_chunk * CHECK_BYTES_PER_POINT
        + memory_limit / 4
        + out.hull * 48
        + b.largest_file * crate::FILE_BYTES_PER_POINT;
    temp.close()
        .map_err(|e| IoError::from_io(Path::new("temporary folder"), e))?;
    Ok(out)
}

fn key_bytes(p: [f64; 2]) -> [u8; 16] {
    let mut b = [0u8; 16];
    b[..8].copy_from_slice(&p[0].to_le_bytes());
    b[8..].copy_from_slice(&p[1].to_le_bytes());
    b
}
