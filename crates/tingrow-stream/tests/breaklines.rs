//! The streaming engine with breaklines against the in-memory constrained Delaunay
//! triangulation: the one streamed mesh and the tiled output are exactly the in-memory CDT's
//! triangle set (as coordinate triples) on LiDAR-like points with a street grid, closed rings,
//! a long diagonal crossing many tiles (longer than a tile), a line through input points and
//! lines whose vertices are input points; the result passes the exact constrained validator;
//! seam vertices agree between tiles; the vertex rule (a line vertex at a point gives it the
//! line's z, other vertices are added, 2-D ones with z from the points' TIN, bit for bit the
//! in-memory join's) holds; crossing lines and 2-D vertices outside the points' hull are typed
//! errors that leave no file.

use std::collections::{BTreeSet, HashMap};
use std::path::{Path, PathBuf};
use std::sync::Arc;

use tingrow_io::{Breaklines, PointCloud, ReadOptions};
use tingrow_stream::{triangulate, Output, StreamError};

mod common;
use common::*;

const OX: f64 = 85_000.0;
const OY: f64 = 447_000.0;

/// A street grid over the left half (from 25 m to 475 m, vertices every 25 m and at every crossing, so streets
/// meet only at shared vertices), square and octagonal rings inside the blocks, one long
/// diagonal over the right half (longer than a tile), and a line from point `a` to point `b`
/// of the cloud (through every point exactly between them on a horizontal line).
/// With `flat`, the streets are 2-D (z from the points' TIN).
fn lines(pts: &[[f64; 2]], flat: bool) -> Breaklines {
    let mut b = Breaklines::default();
    let z = |x: f64, y: f64| 1.0 + (x - OX) * 0.001 + (y - OY) * 0.002;
    let v = |x: f64, y: f64| [OX + x, OY + y, z(OX + x, OY + y)];
    let flat_v = |x: f64, y: f64| {
        [
            OX + x,
            OY + y,
            if flat { f64::NAN } else { z(OX + x, OY + y) },
        ]
    };
    let streets = [50.0, 150.0, 250.0, 350.0, 450.0];
    for &s in &streets {
        let along: Vec<f64> = (1..=19).map(|i| 25.0 * i as f64).collect();
        b.add_line(
            &along.iter().map(|&t| flat_v(s, t)).collect::<Vec<_>>(),
            false,
        );
        b.add_line(
            &along.iter().map(|&t| flat_v(t, s)).collect::<Vec<_>>(),
            false,
        );
    }
    for bx in 0..4 {
        for by in 0..4 {
            let (cx, cy) = (100.0 + 100.0 * bx as f64, 100.0 + 100.0 * by as f64);
            if (bx + by) % 2 == 0 {
                let r = 30.0;
                let ring = [
                    v(cx - r, cy - r),
                    v(cx + r, cy - r),
                    v(cx + r, cy + r),
                    v(cx - r, cy + r),
                ];
                b.add_line(&ring, true);
            } else {
                let ring: Vec<[f64; 3]> = (0..8)
                    .map(|k| {
                        let a = k as f64 * std::f64::consts::FRAC_PI_4;
                        v(cx + 35.0 * a.cos(), cy + 35.0 * a.sin())
                    })
                    .collect();
                b.add_line(&ring, true);
            }
        }
    }
    // The diagonal: two vertices, 600 m apart, over several tiles.
    b.add_line(&[v(560.0, 20.0), v(980.0, 450.0)], false);
    // A line from the first to the last point of the row `with_row` adds to the cloud
    // (through the other points of the row).
    let row: Vec<&[f64; 2]> = pts.iter().filter(|p| p[1] == OY + 700.25).collect();
    assert!(row.len() >= 3, "a line through points");
    let (a, c) = (row[0], row[row.len() - 1]);
    b.add_line(&[[a[0], a[1], 5.0], [c[0], c[1], 6.0]], false);
    b
}

/// `pts` and a row of points at y = 700.25 (exactly) from x = 610 to 950.
fn with_row(mut pts: Vec<[f64; 2]>) -> Vec<[f64; 2]> {
    pts.extend((0..=17).map(|k| [OX + 610.0 + 20.0 * k as f64, OY + 700.25]));
    pts
}

type EdgeKey = [Key; 2];

fn edge_key(p: [f64; 2], q: [f64; 2]) -> EdgeKey {
    let mut e = [key(p), key(q)];
    e.sort();
    e
}

/// The constrained edges of a streamed PLY (its `edge` element).
fn ply_edges(ply: &Ply) -> Vec<EdgeKey> {
    let at = |v: u32| [ply.xyz[v as usize][0], ply.xyz[v as usize][1]];
    ply.edges
        .iter()
        .map(|e| edge_key(at(e[0]), at(e[1])))
        .collect()
}

/// What the in-memory run gives: triangles and constrained edges as coordinates, and the z of
/// each line vertex location.
struct Reference {
    triangles: BTreeSet<TriKey>,
    edges: BTreeSet<EdgeKey>,
    /// z of every line vertex location: the line's, or for a 2-D vertex the point's where it
    /// meets one, else linear on the points' TIN (the CLI's join).
    line_z: HashMap<Key, f64>,
}

/// The in-memory CDT of the inputs and the lines, joined by the CLI's rule.
fn in_memory(paths: &[PathBuf], b: &Breaklines) -> Reference {
    let cloud =
        tingrow_io::read_points_many(paths, &ReadOptions::default(), &tingrow::NoControl).unwrap();
    let mut xy = cloud.xy.clone();
    let mut first: HashMap<Key, u32> = HashMap::new();
    for (i, &p) in xy.iter().enumerate() {
        first.entry(key(p)).or_insert(i as u32);
    }
    // The points' z with the lines' z where a vertex with z meets them, and the points'
    // TIN (first duplicate kept) for 2-D vertices that meet none.
    let mut pz = cloud.z.clone();
    let at_line: HashMap<Key, f64> = b.xyz.iter().map(|v| (key([v[0], v[1]]), v[2])).collect();
    for (i, &p) in cloud.xy.iter().enumerate() {
        if let Some(&lz) = at_line.get(&key(p)) {
            if !lz.is_nan() {
                pz[i] = lz;
            }
        }
    }
    let dt = tingrow::triangulate(&cloud.xy).unwrap();
    let locator = tingrow::Locator::new(&cloud.xy, &dt);
    let mut z = HashMap::new();
    let vertex: Vec<u32> = b
        .xyz
        .iter()
        .map(|&[x, y, vz]| {
            let q = [x, y];
            let want = match (vz.is_nan(), first.get(&key(q))) {
                (false, _) => vz,
                (true, Some(&i)) => pz[i as usize],
                (true, None) => {
                    let t = locator.locate(q).expect("inside the points' hull") as usize;
                    let v = [0, 1, 2].map(|j| dt.triangles[3 * t + j] as usize);
                    let (tz, txy) = (v.map(|w| pz[w]), v.map(|w| cloud.xy[w]));
                    let got = tingrow_stream::linear_z(txy, tz, q);
                    // Linear: between the corners' values.
                    let (lo, hi) = (tz[0].min(tz[1]).min(tz[2]), tz[0].max(tz[1]).max(tz[2]));
                    assert!((lo..=hi).contains(&got), "{got} outside {tz:?}");
                    got
                }
            };
            z.insert(key(q), want);
            *first.entry(key(q)).or_insert_with(|| {
                xy.push(q);
                (xy.len() - 1) as u32
            })
        })
        .collect();
    let segments: Vec<[u32; 2]> = b
        .segments
        .iter()
        .map(|s| [vertex[s[0] as usize], vertex[s[1] as usize]])
        .collect();
    let tri = tingrow::Triangulation::builder()
        .constraints(&segments)
        .build(&xy)
        .unwrap();
    assert!(tingrow::check_constrained_flat(&xy, &tri.triangles, &segments).is_valid());
    let triangles = tri
        .triangle_iter()
        .map(|t| tri_key(t.map(|v| xy[v as usize])))
        .collect();
    let edges = tri
        .constrained_edges()
        .iter()
        .map(|e| edge_key(xy[e[0] as usize], xy[e[1] as usize]))
        .collect();
    Reference {
        triangles,
        edges,
        line_z: z,
    }
}

/// Checks one streamed PLY's vertices (a point's source and z, or a line vertex's) and returns
/// its triangles.
fn checked_triangles(
    ply: &Ply,
    parts: &[PointCloud],
    b: &Breaklines,
    line_z: &HashMap<Key, f64>,
) -> Vec<TriKey> {
    for (v, s) in ply.xyz.iter().zip(&ply.source) {
        let at = key([v[0], v[1]]);
        match parts.get(s[0] as usize) {
            Some(p) => {
                assert_eq!(p.xy[s[1] as usize], [v[0], v[1]], "source of a vertex");
                // A point at a line vertex takes the line's z.
                let want = line_z.get(&at).copied().unwrap_or(p.z[s[1] as usize]);
                assert_eq!(want, v[2], "z of {v:?}");
            }
            None => {
                // An added line vertex: one past the inputs, its number among the vertices.
                assert_eq!(s[0] as usize, parts.len(), "source file of a line vertex");
                let l = b.xyz[s[1] as usize];
                assert_eq!([l[0], l[1]], [v[0], v[1]], "a line vertex as read");
                assert_eq!(
                    line_z[&at].to_bits(),
                    v[2].to_bits(),
                    "z of line vertex {v:?}"
                );
            }
        }
    }
    ply.faces
        .iter()
        .map(|t| {
            let p = t.map(|v| [ply.xyz[v as usize][0], ply.xyz[v as usize][1]]);
            assert!(tingrow::predicates::orient2d(p[0], p[1], p[2]) > 0.0, "CCW");
            tri_key(p)
        })
        .collect()
}

/// The exact constrained validator on a mesh given as coordinate triples, with the lines'
/// segments.
fn assert_valid_cdt(tris: &BTreeSet<TriKey>, b: &Breaklines, name: &str) {
    let mut id: HashMap<Key, u32> = HashMap::new();
    let mut xy: Vec<[f64; 2]> = Vec::new();
    let mut vertex = |k: Key, xy: &mut Vec<[f64; 2]>| {
        *id.entry(k).or_insert_with(|| {
            xy.push([f64::from_bits(k.0), f64::from_bits(k.1)]);
            (xy.len() - 1) as u32
        })
    };
    let mut triangles = Vec::new();
    for t in tris {
        let v = t.map(|k| vertex(k, &mut xy));
        let p = v.map(|i| xy[i as usize]);
        // Keys are sorted; restore counter-clockwise order.
        if tingrow::predicates::orient2d(p[0], p[1], p[2]) > 0.0 {
            triangles.extend_from_slice(&v);
        } else {
            triangles.extend_from_slice(&[v[0], v[2], v[1]]);
        }
    }
    let segments: Vec<[u32; 2]> = b
        .segments
        .iter()
        .map(|s| s.map(|v| vertex(key([b.xyz[v as usize][0], b.xyz[v as usize][1]]), &mut xy)))
        .collect();
    let report = tingrow::check_constrained_flat(&xy, &triangles, &segments);
    assert!(report.is_valid(), "{name}: {report:?}");
}

/// The two triangle sets are equal (else: how many differ, and a few of them).
fn same(got: &BTreeSet<TriKey>, want: &BTreeSet<TriKey>, what: &str) {
    let extra: Vec<_> = got.difference(want).take(3).collect();
    let missing: Vec<_> = want.difference(got).take(3).collect();
    assert!(
        extra.is_empty() && missing.is_empty(),
        "{what}: {} triangles not in the in-memory CDT (e.g. {extra:?}), {} missing (e.g. {missing:?})",
        got.difference(want).count(),
        want.difference(got).count()
    );
}

fn run(
    paths: &[PathBuf],
    options: &tingrow_stream::StreamOptions,
    out: &Output,
) -> tingrow_stream::StreamStats {
    triangulate(
        paths,
        &ReadOptions::default(),
        options,
        out,
        &tingrow::NoControl,
    )
    .unwrap()
    .stats
}

/// Streams the points and lines as one mesh and as tiles and compares both with the
/// in-memory CDT; the one-mesh run's stats.
fn compare(
    name: &str,
    pts: &[[f64; 2]],
    b: Breaklines,
    chunk_points: usize,
    tile: f64,
) -> tingrow_stream::StreamStats {
    let dir = tempfile::tempdir().unwrap();
    let inputs = dir.path().join("in");
    std::fs::create_dir(&inputs).unwrap();
    let paths = write_inputs(&inputs, pts, 3);
    let parts: Vec<PointCloud> = paths
        .iter()
        .map(|p| tingrow_io::read_points(p, &ReadOptions::default()).unwrap())
        .collect();
    let reference = in_memory(&paths, &b);
    let (want, line_z) = (&reference.triangles, &reference.line_z);
    let lines = Some(Arc::new(b.clone()));

    let out = dir.path().join("one.ply");
    let options = stream_options(chunk_points, pts.len()).breaklines(lines.clone());
    let stats = run(&paths, &options, &Output::Mesh(out.clone()));
    let ply = read_ply(&out);
    let got = checked_triangles(&ply, &parts, &b, line_z);
    let got_set: BTreeSet<TriKey> = got.iter().copied().collect();
    assert_eq!(got.len(), got_set.len(), "{name}: a triangle written twice");
    same(&got_set, want, &format!("{name}: the one streamed mesh"));
    assert_valid_cdt(&got_set, &b, name);
    let edges = ply_edges(&ply);
    let edge_set: BTreeSet<EdgeKey> = edges.iter().copied().collect();
    assert_eq!(edges.len(), edge_set.len(), "{name}: an edge listed twice");
    assert!(edge_set == reference.edges, "{name}: the constrained edges");

    let tiles = dir.path().join("tiles");
    let options = stream_options(chunk_points, pts.len())
        .tile_size(Some(tile))
        .breaklines(lines);
    let t = triangulate(
        &paths,
        &ReadOptions::default(),
        &options,
        &Output::Tiles(tiles.clone()),
        &tingrow::NoControl,
    )
    .unwrap();
    assert!(t.tiles.len() > 4, "{name}: several tiles");
    let mut union: Vec<TriKey> = Vec::new();
    let mut union_edges: Vec<EdgeKey> = Vec::new();
    let mut seam: HashMap<Key, [u64; 3]> = HashMap::new();
    for info in &t.tiles {
        let ply = read_ply(&info.path);
        for (v, s) in ply.xyz.iter().zip(&ply.source) {
            let rec = [v[2].to_bits(), s[0] as u64, s[1] as u64];
            let old = seam.insert(key([v[0], v[1]]), rec);
            assert!(old.is_none_or(|o| o == rec), "{name}: seam vertex differs");
        }
        union.extend(checked_triangles(&ply, &parts, &b, line_z));
        union_edges.extend(ply_edges(&ply));
    }
    let edge_set: BTreeSet<EdgeKey> = union_edges.iter().copied().collect();
    assert_eq!(
        union_edges.len(),
        edge_set.len(),
        "{name}: an edge in two tiles"
    );
    assert!(
        edge_set == reference.edges,
        "{name}: the tiles' constrained edges"
    );
    let union_set: BTreeSet<TriKey> = union.iter().copied().collect();
    assert_eq!(
        union.len(),
        union_set.len(),
        "{name}: a triangle in two tiles"
    );
    same(&union_set, want, &format!("{name}: the tiles"));
    stats
}

#[test]
fn streamed_cdt_is_the_in_memory_cdt() {
    let pts = with_row(tingrow_gen::lidar_tile(20_000, 3));
    let b = lines(&pts, false);
    assert!(b.segments.len() > 250);
    compare("lidar-like streets", &pts, b, 256, 250.0);
    // Larger chunks and tiles of another size: other windows, the same triangles.
    let pts = with_row(tingrow_gen::lidar_tile(12_000, 8));
    // 2-D streets: their vertices take z from the points' TIN.
    compare(
        "lidar-like, 2-D streets",
        &pts,
        lines(&pts, true),
        512,
        170.0,
    );
}

/// Dense breaklines: streets every 40 m (a vertex every 10 m, shared at crossings) and a
/// 12 m ring in every block over a LiDAR-like tile. Flat triangles along a breakline have
/// huge disks, on the far side of it or behind it; the finality test looks only at the cap on
/// the triangle's side of a constrained edge and discounts chunks hidden behind one, so no
/// window widens to the whole set (before both, the first window did).
#[test]
fn dense_breaklines_keep_the_windows_small() {
    let pts = tingrow_gen::lidar_tile(60_000, 12);
    let z = |x: f64, y: f64| 1.0 + 0.001 * x + 0.002 * y;
    let mut b = Breaklines::default();
    for k in 1..25 {
        let s = 40.0 * k as f64;
        // A street along y (x = s), then along x (y = s).
        for flip in [false, true] {
            let street: Vec<[f64; 3]> = (1..100)
                .map(|j| {
                    let t = 10.0 * j as f64;
                    let (x, y) = if flip { (t, s) } else { (s, t) };
                    [OX + x, OY + y, z(x, y)]
                })
                .collect();
            b.add_line(&street, false);
        }
    }
    for i in 0..24 {
        for j in 0..24 {
            let (cx, cy) = (20.0 + 40.0 * i as f64, 20.0 + 40.0 * j as f64);
            let ring: Vec<[f64; 3]> = [(-6.0, -6.0), (6.0, -6.0), (6.0, 6.0), (-6.0, 6.0)]
                .iter()
                .map(|&(dx, dy)| [OX + cx + dx, OY + cy + dy, z(cx + dx, cy + dy)])
                .collect();
            b.add_line(&ring, true);
        }
    }
    let segments = b.segments.len();
    assert!(segments > 7000, "{segments}");
    let s = compare("dense breaklines", &pts, b, 512, 250.0);
    let n = s.points;
    eprintln!("{s:?}");
    // (Without the shadow test the first windows widened to the whole set: checked once.)
    assert!(s.peak_window_points < n / 4, "{s:?}");
}

#[test]
fn sparse_windows_with_long_segments_widen_and_stay_exact() {
    // Few points a chunk: windows widen; the diagonal and the grid reach far outside them.
    let pts: Vec<[f64; 2]> = with_row(
        tingrow_gen::uniform(1500, 9)
            .iter()
            .map(|p| [OX + 1000.0 * p[0], OY + 1000.0 * p[1]])
            .collect(),
    );
    let mut b = lines(&pts, true);
    // Vertices of a point of the cloud (the line takes it, with its z).
    // (Two points in the band 505 < x < 555, which no other line enters.)
    let band: Vec<[f64; 2]> = pts
        .iter()
        .filter(|p| (OX + 505.0..OX + 555.0).contains(&p[0]))
        .copied()
        .collect();
    b.add_line(
        &[
            [band[0][0], band[0][1], 42.0],
            [band[1][0], band[1][1], 43.0],
        ],
        false,
    );
    compare("sparse", &pts, b, 8, 200.0);
}

fn error_of(paths: &[PathBuf], b: Breaklines, out: &Path) -> StreamError {
    let options = stream_options(64, 2000).breaklines(Some(Arc::new(b)));
    let e = triangulate(
        paths,
        &ReadOptions::default(),
        &options,
        &Output::Mesh(out.to_path_buf()),
        &tingrow::NoControl,
    )
    .unwrap_err();
    assert!(!out.exists(), "no file on error");
    e
}

#[test]
fn crossing_lines_and_vertices_without_z_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let pts: Vec<[f64; 2]> = tingrow_gen::uniform(2000, 4)
        .iter()
        .map(|p| [100.0 * p[0], 100.0 * p[1]])
        .collect();
    let paths = write_inputs(dir.path(), &pts, 2);
    let out = dir.path().join("out.ply");
    let mut b = Breaklines::default();
    b.add_line(&[[10.0, 10.0, 1.0], [90.0, 90.0, 1.0]], false);
    b.add_line(&[[10.0, 90.0, 1.0], [90.0, 10.0, 1.0]], false);
    let e = error_of(&paths, b, &out).to_string();
    assert!(e.contains("constraints-cross"), "{e}");
    assert!(
        e.contains("(10, 10) - (90, 90)"),
        "names both segments: {e}"
    );
    let mut b = Breaklines::default();
    b.add_line(&[[-10.0, 10.0, f64::NAN], [90.0, 20.0, 1.0]], false);
    let e = error_of(&paths, b, &out).to_string();
    assert!(e.contains("(-10, 10) has no z and lies outside"), "{e}");
}
