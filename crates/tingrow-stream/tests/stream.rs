//! The streaming engine against the in-memory engine: the streamed single mesh and the tiled
//! output are exactly the in-memory engine's triangle set (as coordinate triples) on uniform,
//! clustered, LiDAR-like, grid (every square cocircular), contour, sparse-tile and concave
//! (a notch, a staircase) inputs, split
//! over several files with duplicates across them; every vertex's source (file, point) names
//! an input point at the same place; the memory model stays within the limit; bad input
//! leaves no file.

use std::collections::{BTreeSet, HashMap};
use std::path::{Path, PathBuf};

use tingrow::Duplicates;
use tingrow_io::{PointCloud, ReadOptions};
use tingrow_stream::{triangulate, Output, StreamError, StreamOptions};

mod common;
use common::*;

/// The in-memory engine's triangles of the inputs, as coordinate triples.
fn in_memory(paths: &[PathBuf]) -> (PointCloud, BTreeSet<TriKey>) {
    let cloud =
        tingrow_io::read_points_many(paths, &ReadOptions::default(), &tingrow::NoControl).unwrap();
    let tri = tingrow::triangulate(&cloud.xy).unwrap();
    let set = tri
        .triangle_iter()
        .map(|t| tri_key(t.map(|v| cloud.xy[v as usize])))
        .collect();
    (cloud, set)
}

/// Checks one streamed PLY's vertices against the inputs and returns its triangles; every
/// vertex is used, distinct, and its source names an input point at the same place.
fn mesh_triangles(ply: &Ply, parts: &[PointCloud]) -> Vec<TriKey> {
    let mut seen = BTreeSet::new();
    for (v, s) in ply.xyz.iter().zip(&ply.source) {
        let p = &parts[s[0] as usize];
        assert_eq!(p.xy[s[1] as usize], [v[0], v[1]], "source of a vertex");
        assert_eq!(p.z[s[1] as usize], v[2], "z of the source point");
        assert!(seen.insert(key([v[0], v[1]])), "a vertex written twice");
    }
    let mut used = vec![false; ply.xyz.len()];
    let tris = ply
        .faces
        .iter()
        .map(|t| {
            for &v in t {
                used[v as usize] = true;
            }
            let p = t.map(|v| [ply.xyz[v as usize][0], ply.xyz[v as usize][1]]);
            assert!(tingrow::predicates::orient2d(p[0], p[1], p[2]) > 0.0, "CCW");
            tri_key(p)
        })
        .collect();
    assert!(used.iter().all(|&u| u), "every vertex has a triangle");
    tris
}

/// Streams `pts` (split over files) as one mesh and as tiles and compares both with the
/// in-memory triangulation; returns the one-mesh run's stats.
fn compare(
    name: &str,
    pts: &[[f64; 2]],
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
    let (_, want) = in_memory(&paths);
    let temp = dir.path().join("temp");
    std::fs::create_dir(&temp).unwrap();

    let out = dir.path().join("one.ply");
    let options = stream_options(chunk_points, pts.len()).temp_dir(Some(temp.clone()));
    let summary = triangulate(
        &paths,
        &ReadOptions::default(),
        &options,
        &Output::Mesh(out.clone()),
        &tingrow::NoControl,
    )
    .unwrap();
    let ply = read_ply(&out);
    let got = mesh_triangles(&ply, &parts);
    let got_set: BTreeSet<TriKey> = got.iter().copied().collect();
    assert_eq!(got.len(), got_set.len(), "{name}: a triangle written twice");
    assert_eq!(got_set, want, "{name}: the one streamed mesh");
    assert_eq!(summary.stats.triangles as usize, want.len());
    assert_eq!(
        std::fs::read_dir(&temp).unwrap().count(),
        0,
        "{name}: chunk files left"
    );
    // First policy: every duplicate keeps the first file's z (from part0).
    assert!(
        ply.source.iter().all(|s| s[0] < 3),
        "{name}: first keeps the earlier file"
    );

    let tiles = dir.path().join("tiles");
    let options = stream_options(chunk_points, pts.len()).tile_size(Some(tile));
    let t = triangulate(
        &paths,
        &ReadOptions::default(),
        &options,
        &Output::Tiles(tiles.clone()),
        &tingrow::NoControl,
    )
    .unwrap();
    let mut union: Vec<TriKey> = Vec::new();
    let mut where_: HashMap<Key, [u64; 3]> = HashMap::new();
    for info in &t.tiles {
        let ply = read_ply(&info.path);
        assert_eq!(ply.faces.len() as u64, info.triangles);
        for (v, s) in ply.xyz.iter().zip(&ply.source) {
            // A vertex on a seam is the same vertex (coordinates, z, source) in every tile.
            let rec = [v[2].to_bits(), s[0] as u64, s[1] as u64];
            let old = where_.insert(key([v[0], v[1]]), rec);
            assert!(old.is_none_or(|o| o == rec), "{name}: seam vertex differs");
        }
        union.extend(mesh_triangles(&ply, &parts));
    }
    let union_set: BTreeSet<TriKey> = union.iter().copied().collect();
    assert_eq!(
        union.len(),
        union_set.len(),
        "{name}: a triangle in two tiles"
    );
    assert_eq!(union_set, want, "{name}: the tiles");
    let index: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(tiles.join("tiles.json")).unwrap()).unwrap();
    assert_eq!(index["tile_size"].as_f64(), Some(tile));
    assert_eq!(index["triangles"].as_u64(), Some(want.len() as u64));
    assert_eq!(index["tiles"].as_array().unwrap().len(), t.tiles.len());
    assert!(t.tiles.len() > 1, "{name}: several tiles");
    // Only the tiles and the index are left in the folder.
    assert_eq!(
        std::fs::read_dir(&tiles).unwrap().count(),
        t.tiles.len() + 1,
        "{name}: staging left"
    );
    summary.stats
}

#[test]
fn streamed_meshes_are_the_in_memory_triangle_set() {
    let s = compare("uniform", &tingrow_gen::uniform(20_000, 1), 256, 0.25);
    assert!(s.tile_columns * s.tile_rows > 4, "{s:?}");
    assert!(s.duplicates > 0, "duplicates across files merged");
    compare("clustered", &tingrow_gen::clustered(20_000, 2), 256, 0.3);
    compare(
        "lidar-like",
        &tingrow_gen::lidar_tile(20_000, 3),
        256,
        250.0,
    );
    // Every square cocircular: the one perturbed triangulation, across tile seams too.
    compare("grid", &tingrow_gen::grid(120, 110), 200, 30.0);
    compare(
        "contours",
        &tingrow_gen::shapes::contours(10_000, 4),
        256,
        40.0,
    );
    // Tiles with few points (a handful a chunk): windows must widen.
    let s = compare("sparse", &tingrow_gen::uniform(600, 5), 4, 0.2);
    assert!(s.tile_columns * s.tile_rows > 4, "{s:?}");
    // Points on one circle: nothing is final until the window is everything.
    let s = compare("circle", &tingrow_gen::circle(400, 6), 8, 0.5);
    assert!(s.widened > 0 && s.peak_window_points >= 400 + 20, "{s:?}");
}

/// Points in unit blocks placed at `blocks` (block `(c, r)` covers `[c, c + 1] × [r, r + 1]`),
/// shifted by `shift`, `per` uniform points a block.
fn blocks(blocks: &[(i32, i32)], per: usize, shift: [f64; 2]) -> Vec<[f64; 2]> {
    blocks
        .iter()
        .enumerate()
        .flat_map(|(k, &(c, r))| {
            tingrow_gen::uniform(per, 40 + k as u64)
                .into_iter()
                .map(move |p| [p[0] + c as f64 + shift[0], p[1] + r as f64 + shift[1]])
        })
        .collect()
}

/// Concave outlines, whose empty parts make the triangles with the widest disks (BENCHMARKS.md,
/// "Concave outlines"): a row of blocks with one more above its first (a notch) and a
/// diagonal staircase of blocks, at negative coordinates (where the share's lexicographic
/// order differs from the raw bits' order). The streamed meshes are the in-memory triangle
/// set.
#[test]
fn concave_outlines_are_the_in_memory_triangle_set() {
    let notch = blocks(
        &[(0, 0), (1, 0), (2, 0), (3, 0), (0, 1)],
        1500,
        [-2.5, -1.25],
    );
    let s = compare("notch", &notch, 64, 0.5);
    assert!(s.tile_columns * s.tile_rows > 4, "{s:?}");
    let stairs = blocks(&[(0, 0), (1, 1), (2, 2), (3, 3)], 1500, [-2.0, -2.0]);
    let s = compare("staircase", &stairs, 64, 0.5);
    assert!(s.tile_columns * s.tile_rows > 4, "{s:?}");
}

/// Shapes whose windows all widen to (nearly) the whole set: points on one circle, two rows
/// nearly collinear in floating point or at the mm rounding, two circles side by side. The
/// streamed meshes are the in-memory triangle set, and the sweep's growth work stays a small
/// multiple of `n` however many tiles there are: a widened window is grown once and the tiles
/// inside it take their share from it (without that, every tile grew the whole set again:
/// `window_points` ≈ tiles × n).
#[test]
fn windows_that_widen_far_are_grown_once() {
    let two_circles = |n: usize, seed: u64| {
        let mut p = tingrow_gen::circle(n / 2, seed);
        p.extend(
            tingrow_gen::circle(n - n / 2, seed + 1)
                .iter()
                .map(|q| [q[0] + 3.0, q[1]]),
        );
        p
    };
    let families: [(&str, Vec<[f64; 2]>, f64); 4] = [
        ("circle", tingrow_gen::circle(4000, 21), 0.3),
        (
            "two rows, float",
            tingrow_gen::shapes::two_rows_float(4000, 22),
            300.0,
        ),
        (
            "two rows, mm",
            tingrow_gen::shapes::two_rows_mm(4000, 23),
            300.0,
        ),
        ("two circles", two_circles(4000, 24), 0.4),
    ];
    for (name, pts, tile) in families {
        let n = pts.len() as u64;
        let s = compare(name, &pts, 16, tile);
        eprintln!(
            "{name}: {} tiles with points, {} windows, {} reused, window points {} = {:.2} n, peak {}",
            s.tiles_with_points,
            s.windows,
            s.tiles_reused,
            s.window_points,
            s.window_points as f64 / n as f64,
            s.peak_window_points
        );
        assert!(s.tiles_with_points >= 10, "{name}: {s:?}");
        // Without the reuse: about (tiles with points) × n (two circles: 58k window points
        // at 24 tiles when each tile widened its own window, 121k without any reuse). With
        // it a few windows of up to n points and the whole set's hull vertices, however many
        // tiles.
        assert!(s.windows <= 8, "{name}: {s:?}");
        assert!(s.window_points <= 6 * n, "{name}: {s:?}");
        assert!(s.tiles_reused + 2 >= s.tiles_with_points, "{name}: {s:?}");
    }
}

#[test]
fn the_memory_model_stays_within_the_limit() {
    let dir = tempfile::tempdir().unwrap();
    let pts = tingrow_gen::uniform(200_000, 9);
    let paths = write_inputs(dir.path(), &pts, 2);
    let out = dir.path().join("m.ply");
    let limit = 8u64 << 20;
    let s = triangulate(
        &paths,
        &ReadOptions::default(),
        &StreamOptions::default().memory_limit(limit),
        &Output::Mesh(out),
        &tingrow::NoControl,
    )
    .unwrap()
    .stats;
    assert!(s.tile_columns * s.tile_rows > 1, "{s:?}");
    // The window part of the model is planned within three quarters of the limit; the
    // bucketing part holds one input file (100k points here), which the limit cannot split.
    assert!(
        s.peak_window_points * tingrow_stream::WINDOW_BYTES_PER_POINT <= limit,
        "{s:?}"
    );
    assert!(s.peak_buffer_bytes <= limit / 4 + 64, "{s:?}");
    assert!(s.peak_window_points < 200_000 / 2, "{s:?}");
    eprintln!("{s:?}");
    // The front (vertices with triangles still to come) is a band, not the set.
    assert!(s.peak_front_vertices < 200_000 / 4, "{s:?}");
}

#[test]
fn duplicates_follow_the_policy_across_files() {
    let dir = tempfile::tempdir().unwrap();
    let pts = tingrow_gen::uniform(3000, 11);
    let paths = write_inputs(dir.path(), &pts, 2);
    let parts: Vec<PointCloud> = paths
        .iter()
        .map(|p| tingrow_io::read_points(p, &ReadOptions::default()).unwrap())
        .collect();
    for policy in Duplicates::ALL {
        let out = dir.path().join(format!("{}.ply", policy.name()));
        triangulate(
            &paths,
            &ReadOptions::default(),
            &stream_options(64, pts.len()).duplicates(policy),
            &Output::Mesh(out.clone()),
            &tingrow::NoControl,
        )
        .unwrap();
        let ply = read_ply(&out);
        mesh_triangles(&ply, &parts);
        // The in-memory engine's choice: z of the representative.
        let cloud =
            tingrow_io::read_points_many(&paths, &ReadOptions::default(), &tingrow::NoControl)
                .unwrap();
        let tri = tingrow::Triangulation::builder()
            .duplicates(policy)
            .build_with_z(&cloud.xy, &cloud.z)
            .unwrap();
        let want: HashMap<Key, u64> = tri
            .triangles
            .iter()
            .map(|&v| (key(cloud.xy[v as usize]), cloud.z[v as usize].to_bits()))
            .collect();
        let got: HashMap<Key, u64> = ply
            .xyz
            .iter()
            .map(|v| (key([v[0], v[1]]), v[2].to_bits()))
            .collect();
        assert_eq!(got, want, "{}", policy.name());
    }
}

#[test]
fn bad_input_is_a_typed_error_and_leaves_no_file() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let out = d.join("never.ply");
    let run = |inputs: &[PathBuf], o: &Output| {
        triangulate(
            inputs,
            &ReadOptions::default(),
            &stream_options(64, 500).temp_dir(Some(d.join("t"))),
            o,
            &tingrow::NoControl,
        )
    };
    std::fs::create_dir(d.join("t")).unwrap();
    // A truncated file after a good one.
    let good = write_inputs(d, &tingrow_gen::uniform(500, 1), 1);
    let bad = d.join("bad.ply");
    let bytes = std::fs::read(&good[0]).unwrap();
    std::fs::write(&bad, &bytes[..bytes.len() - 100]).unwrap();
    let e = run(&[good[0].clone(), bad], &Output::Mesh(out.clone())).unwrap_err();
    assert!(
        matches!(&e, StreamError::Io(io) if io.kind().name() == "truncated"),
        "{e}"
    );
    // Collinear points.
    let line: Vec<[f64; 2]> = (0..50).map(|i| [i as f64, 2.0 * i as f64]).collect();
    let lp = d.join("line.csv");
    let text: String = line
        .iter()
        .map(|p| format!("{},{}\n", p[0], p[1]))
        .collect();
    std::fs::write(&lp, format!("x,y\n{text}")).unwrap();
    let e = run(std::slice::from_ref(&lp), &Output::Mesh(out.clone())).unwrap_err();
    assert!(
        matches!(&e, StreamError::Core(c) if c.kind() == "all-collinear"),
        "{e}"
    );
    // Mixed z.
    let e = run(&[good[0].clone(), lp], &Output::Mesh(out.clone())).unwrap_err();
    assert!(
        matches!(&e, StreamError::Io(io) if io.kind().name() == "mixed-inputs"),
        "{e}"
    );
    // Tiles need a tile size.
    let e = run(&good, &Output::Tiles(d.join("tiles"))).unwrap_err();
    assert!(matches!(e, StreamError::Options(_)));
    assert!(!out.exists());
    assert_eq!(
        std::fs::read_dir(d.join("t")).unwrap().count(),
        0,
        "chunks left"
    );
}

#[test]
fn the_streaming_validator_accepts_the_tins_and_rejects_broken_ones() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let pts = tingrow_gen::lidar_tile(6000, 21);
    let paths = write_inputs(d, &pts, 2);
    let out = d.join("one.ply");
    triangulate(
        &paths,
        &ReadOptions::default(),
        &stream_options(128, pts.len()),
        &Output::Mesh(out.clone()),
        &tingrow::NoControl,
    )
    .unwrap();
    let tiles = d.join("tiles");
    triangulate(
        &paths,
        &ReadOptions::default(),
        &stream_options(128, pts.len()).tile_size(Some(300.0)),
        &Output::Tiles(tiles.clone()),
        &tingrow::NoControl,
    )
    .unwrap();
    let limit = 1u64 << 20; // chunks of about 1024 points: several chunks
    let check = |mesh: &Path| {
        tingrow_stream::check::check(
            &paths,
            &ReadOptions::default(),
            mesh,
            None,
            limit,
            &tingrow::NoControl,
        )
        .unwrap()
    };
    for mesh in [&out, &tiles] {
        let v = check(mesh);
        assert!(v.is_valid(), "{}: {:?}", mesh.display(), v.problems);
        assert_eq!(v.points, 6000);
        assert!(v.interior_edges > 0 && v.largest_chunk < 6000, "{v:?}");
    }
    // Broken meshes: a triangle turned clockwise, a triangle dropped, an edge flipped.
    let bytes = std::fs::read(&out).unwrap();
    let ply = read_ply(&out);
    let body = bytes.len() - 13 * ply.faces.len();
    let face_at = |t: usize| body + 13 * t;
    let write = |name: &str, b: &[u8]| {
        let p = d.join(name);
        std::fs::write(&p, b).unwrap();
        p
    };
    let mut cw = bytes.clone();
    let f = face_at(5);
    let (one, two) = (f + 1, f + 5);
    for k in 0..4 {
        cw.swap(one + k, two + k);
    }
    assert!(!check(&write("cw.ply", &cw)).is_valid());
    // Drop the last triangle (and fix the header's count).
    let text = String::from_utf8_lossy(&bytes[..body]).into_owned();
    let n = ply.faces.len();
    let header_end = text.find("end_header\n").unwrap() + 11;
    let fixed = text[..header_end].replace(
        &format!("element face {n}"),
        &format!("element face {}", n - 1),
    );
    let mut dropped = fixed.into_bytes();
    dropped.extend_from_slice(&bytes[header_end..bytes.len() - 13]);
    let v = check(&write("dropped.ply", &dropped));
    assert!(!v.is_valid(), "{v:?}");
    // Flip the shared edge of two neighbouring triangles: still a triangulation, not Delaunay.
    let mut by_edge: HashMap<(u32, u32), usize> = HashMap::new();
    let mut pair = None;
    for (t, f) in ply.faces.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (f[k], f[(k + 1) % 3]);
            if let Some(&u) = by_edge.get(&(b, a)) {
                pair = Some((u, t, a, b));
            }
            by_edge.insert((a, b), t);
        }
        if pair.is_some() {
            break;
        }
    }
    let (u, t, a, b) = pair.unwrap();
    let apex = |f: [u32; 3]| *f.iter().find(|&&v| v != a && v != b).unwrap();
    let (c, e) = (apex(ply.faces[t]), apex(ply.faces[u]));
    // t = (a, b, c) has edge a→b, u has b→a with apex e; the flipped pair is (c, e, b), (e, c, a).
    let put = |buf: &mut Vec<u8>, t: usize, f: [u32; 3]| {
        let o = face_at(t);
        for k in 0..3 {
            buf[o + 1 + 4 * k..o + 5 + 4 * k].copy_from_slice(&(f[k] as i32).to_le_bytes());
        }
    };
    let xy = |v: u32| [ply.xyz[v as usize][0], ply.xyz[v as usize][1]];
    let convex = tingrow::predicates::orient2d(xy(c), xy(e), xy(b)) > 0.0
        && tingrow::predicates::orient2d(xy(e), xy(c), xy(a)) > 0.0;
    if convex {
        let mut flipped = bytes.clone();
        put(&mut flipped, t, [c, e, b]);
        put(&mut flipped, u, [e, c, a]);
        let v = check(&write("flipped.ply", &flipped));
        assert!(!v.is_valid(), "{v:?}");
        assert!(
            v.problems.iter().any(|p| p.contains("locally Delaunay")),
            "{v:?}"
        );
    }
}

/// Uniform points in a square, mm-rounded: the hull runs along the square's sides within
/// millimetres, and the slivers there have disks reaching far along the side into the next
/// tiles' chunks, whose points are all outside them. Those tiles are finished by a small patch
/// window (or by the points of those chunks) instead of growing their whole window again.
/// The streamed triangles are still exactly the in-memory set, and any number of threads
/// writes the same bytes.
#[test]
fn slivers_along_the_edge_are_patched_not_widened() {
    let n = 60_000;
    let pts: Vec<[f64; 2]> = tingrow_gen::uniform(n, 31)
        .iter()
        .map(|p| p.map(|v| (v * 1_000_000.0).round() / 1000.0))
        .collect();
    let s = compare("mm square", &pts, 64, 250.0);
    eprintln!("{s:?}");
    assert!(s.patched > 0 && s.proven_by_points > 0, "{s:?}");
    // (A patch may hold a third of a planned window: these windows are small, so some tiles
    // still widen; at 1 GiB a patch is a few percent of its window.)
    assert!(s.widened < s.tiles_with_points, "{s:?}");

    let dir = tempfile::tempdir().unwrap();
    let paths = write_inputs(dir.path(), &pts, 2);
    let run = |threads: usize| {
        let out = dir.path().join(format!("t{threads}.ply"));
        triangulate(
            &paths,
            &ReadOptions::default(),
            &stream_options(64, n).threads(threads),
            &Output::Mesh(out.clone()),
            &tingrow::NoControl,
        )
        .unwrap();
        std::fs::read(out).unwrap()
    };
    assert!(run(1) == run(2), "two threads wrote other bytes");
}
