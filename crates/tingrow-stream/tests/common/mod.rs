//! Helpers shared by the streaming tests: keys of locations and triangles, an independent
//! reader of the streamed PLY, the split input files and the small-window options.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use tingrow_io::{PointCloud, WritePointsOptions};
use tingrow_stream::StreamOptions;

pub type Key = (u64, u64);
pub type TriKey = [Key; 3];

pub fn key(p: [f64; 2]) -> Key {
    ((p[0] + 0.0).to_bits(), (p[1] + 0.0).to_bits())
}

/// A triangle as its sorted vertex coordinates.
pub fn tri_key(pts: [[f64; 2]; 3]) -> TriKey {
    let mut k = [key(pts[0]), key(pts[1]), key(pts[2])];
    k.sort();
    k
}

/// One PLY written by the streaming engine, parsed independently of tingrow-io: vertices
/// (x, y, z, source file, source point) and faces.
pub struct Ply {
    pub xyz: Vec<[f64; 3]>,
    pub source: Vec<[u32; 2]>,
    pub faces: Vec<[u32; 3]>,
    /// The `edge` element (constrained edges), when there is one.
    pub edges: Vec<[u32; 2]>,
}

pub fn read_ply(path: &Path) -> Ply {
    let bytes = std::fs::read(path).expect("read ply");
    let end = bytes
        .windows(11)
        .position(|w| w == b"end_header\n")
        .expect("header")
        + 11;
    let header = std::str::from_utf8(&bytes[..end]).expect("ascii header");
    let mut nv = 0usize;
    let mut nf = 0usize;
    let mut ne = 0usize;
    let mut props: Vec<(String, usize)> = Vec::new();
    let mut in_vertex = false;
    for line in header.lines() {
        let w: Vec<&str> = line.split_whitespace().collect();
        match w.as_slice() {
            ["element", "vertex", n] => {
                nv = n.parse().unwrap();
                in_vertex = true;
            }
            ["element", "face", n] => {
                nf = n.parse().unwrap();
                in_vertex = false;
            }
            ["element", "edge", n] => {
                ne = n.parse().unwrap();
                in_vertex = false;
            }
            ["property", t, name] if in_vertex => {
                let size = match *t {
                    "double" => 8,
                    "uint" => 4,
                    "uchar" => 1,
                    "ushort" => 2,
                    other => panic!("type {other}"),
                };
                props.push((name.to_string(), size));
            }
            _ => {}
        }
    }
    let stride: usize = props.iter().map(|p| p.1).sum();
    let offset = |name: &str| {
        let mut o = 0;
        for (n, s) in &props {
            if n == name {
                return o;
            }
            o += s;
        }
        panic!("no property {name}")
    };
    let (ox, oy, oz, of, op) = (
        offset("x"),
        offset("y"),
        offset("z"),
        offset("source_file"),
        offset("source_point"),
    );
    let mut xyz = Vec::with_capacity(nv);
    let mut source = Vec::with_capacity(nv);
    for v in 0..nv {
        let r = &bytes[end + v * stride..end + (v + 1) * stride];
        let f = |o: usize| f64::from_le_bytes(r[o..o + 8].try_into().unwrap());
        let u = |o: usize| u32::from_le_bytes(r[o..o + 4].try_into().unwrap());
        xyz.push([f(ox), f(oy), f(oz)]);
        source.push([u(of), u(op)]);
    }
    let base = end + nv * stride;
    assert_eq!(
        bytes.len(),
        base + 13 * nf + 8 * ne,
        "{}: size",
        path.display()
    );
    let faces = (0..nf)
        .map(|t| {
            let r = &bytes[base + 13 * t..base + 13 * (t + 1)];
            assert_eq!(r[0], 3);
            let i = |k: usize| i32::from_le_bytes(r[1 + 4 * k..5 + 4 * k].try_into().unwrap());
            let t = [i(0), i(1), i(2)];
            assert!(t.iter().all(|&v| v >= 0 && (v as usize) < nv));
            [t[0] as u32, t[1] as u32, t[2] as u32]
        })
        .collect();
    let base = base + 13 * nf;
    let edges = (0..ne)
        .map(|e| {
            let r = &bytes[base + 8 * e..base + 8 * (e + 1)];
            let i = |k: usize| i32::from_le_bytes(r[4 * k..4 * k + 4].try_into().unwrap());
            let e = [i(0), i(1)];
            assert!(e.iter().all(|&v| v >= 0 && (v as usize) < nv));
            [e[0] as u32, e[1] as u32]
        })
        .collect();
    Ply {
        xyz,
        source,
        faces,
        edges,
    }
}

/// Writes `pts` as `parts` PLY point files (doubles: exact), z a function of the index; the
/// last file repeats every 7th point of the first at another z (duplicates across files).
pub fn write_inputs(dir: &Path, pts: &[[f64; 2]], parts: usize) -> Vec<PathBuf> {
    let mut paths = Vec::new();
    let per = pts.len().div_ceil(parts);
    for (k, chunk) in pts.chunks(per).enumerate() {
        let z: Vec<f64> = (0..chunk.len()).map(|i| (i % 97) as f64 * 0.25).collect();
        let cloud = PointCloud::from_xyz(chunk.to_vec(), Some(z));
        let path = dir.join(format!("part{k}.ply"));
        tingrow_io::write_points(&path, &cloud, &WritePointsOptions::default()).unwrap();
        paths.push(path);
    }
    let again: Vec<[f64; 2]> = pts[..per.min(pts.len())]
        .iter()
        .step_by(7)
        .copied()
        .collect();
    let z: Vec<f64> = (0..again.len()).map(|i| 100.0 + i as f64).collect();
    let path = dir.join(format!("part{parts}.ply"));
    tingrow_io::write_points(
        &path,
        &PointCloud::from_xyz(again, Some(z)),
        &WritePointsOptions::default(),
    )
    .unwrap();
    paths.push(path);
    paths
}

/// Small chunks, and a memory limit that plans windows of about an eighth of the `n` points
/// (so that there are many tiles).
pub fn stream_options(chunk_points: usize, n: usize) -> StreamOptions {
    let window = (n as u64 / 8).max(9 * chunk_points as u64);
    StreamOptions::default()
        .memory_limit(window * tingrow_stream::WINDOW_BYTES_PER_POINT * 4 / 3 + 4)
        .chunk_points(chunk_points)
}
