//! The staged job (`tingrow_stream::job`, what `tingrow.dask` runs on a cluster) against the
//! single-process tiled run: the files' parts bucketed in any order, one of them twice, and
//! tiles run in any order, one of them twice (tasks re-run after their worker died), give
//! byte-identical tile files and the same `tiles.json` (also on points
//! of one circle, where one task's window serves every tile); the job folder
//! is gone afterwards; a bad input fails `prepare` and leaves no job folder. (The
//! single-process tiled output is proven equal to the in-memory triangle set in
//! `tests/stream.rs`.)

use std::path::{Path, PathBuf};

use tingrow_io::{PointCloud, ReadOptions, WritePointsOptions};
use tingrow_stream::job::{self, TileResult};
use tingrow_stream::{triangulate, Output, StreamOptions};

fn write_inputs(dir: &Path, pts: &[[f64; 2]], parts: usize) -> Vec<PathBuf> {
    let per = pts.len().div_ceil(parts);
    pts.chunks(per)
        .enumerate()
        .map(|(k, chunk)| {
            let z: Vec<f64> = (0..chunk.len()).map(|i| (i % 31) as f64 * 0.5).collect();
            let path = dir.join(format!("part{k}.ply"));
            let cloud = PointCloud::from_xyz(chunk.to_vec(), Some(z));
            tingrow_io::write_points(&path, &cloud, &WritePointsOptions::default()).unwrap();
            path
        })
        .collect()
}

fn options(tile: f64) -> StreamOptions {
    StreamOptions::default()
        .chunk_points(128)
        .tile_size(Some(tile))
}

fn staged(paths: &[PathBuf], tile: f64, work: &Path, out: &Path) -> Vec<TileResult> {
    let jobdir = work.join("job");
    let read = ReadOptions::default();
    let planned = job::plan(paths, &read, &options(tile), &jobdir, &tingrow::NoControl).unwrap();
    assert_eq!(planned.files.len(), paths.len());
    // The files' parts in reverse order, the last one twice (a task re-run after its worker
    // died finds its part done).
    for k in (0..paths.len()).rev() {
        job::bucket_part(&jobdir, k, &read, &tingrow::NoControl).unwrap();
    }
    job::bucket_part(&jobdir, 0, &read, &tingrow::NoControl).unwrap();
    let prepared = job::merge(&jobdir).unwrap();
    assert!(!jobdir.join("parts").exists(), "the parts are merged away");
    assert_eq!(prepared.files.len(), paths.len());
    assert!(prepared.tiles.len() > 3, "{prepared:?}");
    // Each tile's points, for the scheduler's estimate: every point in exactly one tile.
    assert_eq!(prepared.tile_points.len(), prepared.tiles.len());
    assert_eq!(prepared.outline_chunks.len(), prepared.tiles.len());
    assert!(prepared.tile_points.iter().all(|&n| n > 0));
    assert_eq!(prepared.tile_points.iter().sum::<u64>(), prepared.points);
    let mut results = Vec::new();
    // Reverse sweep order, and the first tile once more at the end (a re-run).
    for &(c, r) in prepared.tiles.iter().rev() {
        results.push(job::run_tile(&jobdir, c, r, out).unwrap());
    }
    let (c, r) = prepared.tiles[0];
    let again = job::run_tile(&jobdir, c, r, out).unwrap();
    assert_eq!(
        &again,
        results.last().unwrap(),
        "a re-run gives the same tile"
    );
    results.pop();
    results.push(again);
    job::finish(&jobdir, out, &results).unwrap();
    assert!(!jobdir.exists(), "the job folder is removed");
    results
}

#[test]
fn staged_tiles_are_the_single_process_tiles_byte_for_byte() {
    for (name, pts, tile) in [
        ("uniform", tingrow_gen::uniform(6_000, 11), 0.3),
        ("lidar-like", tingrow_gen::lidar_tile(6_000, 12), 300.0),
        ("grid", tingrow_gen::grid(70, 80), 20.0),
        // Every window widens to the whole set: the first task grows it and writes every
        // tile; the other tasks return the results it recorded.
        ("circle", tingrow_gen::circle(3_000, 13), 0.3),
        // Every third point again in a later file (other z): exact duplicates across files,
        // merged under the policy in input order, which the parts must keep.
        (
            "duplicates across files",
            {
                let mut p = tingrow_gen::lidar_tile(4_000, 14);
                let again: Vec<_> = p.iter().step_by(3).copied().collect();
                p.extend(again);
                p
            },
            300.0,
        ),
    ] {
        let dir = tempfile::tempdir().unwrap();
        let inputs = dir.path().join("in");
        std::fs::create_dir(&inputs).unwrap();
        let paths = write_inputs(&inputs, &pts, 3);
        let single = dir.path().join("single");
        let summary = triangulate(
            &paths,
            &ReadOptions::default(),
            &options(tile),
            &Output::Tiles(single.clone()),
            &tingrow::NoControl,
        )
        .unwrap();
        let out = dir.path().join("staged");
        let results = staged(&paths, tile, dir.path(), &out);
        let written: Vec<_> = results.iter().filter_map(|r| r.tile.clone()).collect();
        if name == "circle" {
            let grown = results.iter().filter(|r| r.windows > 0).count();
            assert!(
                grown <= 2 && results.len() > 8,
                "{name}: {grown} tasks grew a window: {results:?}"
            );
        }
        assert_eq!(written.len(), summary.tiles.len(), "{name}: tile count");
        for t in &summary.tiles {
            let name_ = t.path.file_name().unwrap();
            let a = std::fs::read(&t.path).unwrap();
            let b = std::fs::read(out.join(name_)).unwrap();
            assert!(a == b, "{name}: tile {name_:?} differs");
        }
        let index = |d: &Path| -> serde_json::Value {
            serde_json::from_str(&std::fs::read_to_string(d.join("tiles.json")).unwrap()).unwrap()
        };
        let (a, b) = (index(&single), index(&out));
        for k in [
            "origin",
            "tile_size",
            "columns",
            "rows",
            "points",
            "triangles",
            "vertices",
            "tiles",
            "crs",
        ] {
            assert_eq!(a[k], b[k], "{name}: tiles.json {k}");
        }
        // Gathered into one triangulation of the points in input order: the in-memory
        // engine's, with its half-edges, hull and representatives.
        let cloud =
            tingrow_io::read_points_many(&paths, &ReadOptions::default(), &tingrow::NoControl)
                .unwrap();
        let counts: Vec<u64> = paths
            .iter()
            .map(|p| {
                tingrow_io::read_points(p, &ReadOptions::default())
                    .unwrap()
                    .len() as u64
            })
            .collect();
        let tile_paths: Vec<PathBuf> = written.iter().map(|t| t.path.clone()).collect();
        let got = job::gather(&cloud.xy, &counts, &tile_paths).unwrap();
        assert!(
            tingrow::check_flat(&cloud.xy, &got.triangles).is_valid(),
            "{name}"
        );
        let want = tingrow::triangulate(&cloud.xy).unwrap();
        let sorted = |t: &[u32]| {
            let mut v: Vec<[u32; 3]> = t
                .chunks_exact(3)
                .map(|c| {
                    let mut c = [c[0], c[1], c[2]];
                    c.sort_unstable();
                    c
                })
                .collect();
            v.sort_unstable();
            v
        };
        assert_eq!(
            sorted(&got.triangles),
            sorted(&want.triangles),
            "{name}: gathered"
        );
        assert_eq!(got.vertex_of, want.vertex_of, "{name}: representatives");
        let mut h1 = got.hull.clone();
        let mut h2 = want.hull.clone();
        h1.sort_unstable();
        h2.sort_unstable();
        assert_eq!(h1, h2, "{name}: hull");
        for (e, &t) in got.halfedges.iter().enumerate() {
            if t != tingrow::NONE {
                assert_eq!(got.halfedges[t as usize], e as u32, "{name}: twins");
            }
        }
        // A tile missing is a gap, reported, never a partial triangulation.
        let err = job::gather(&cloud.xy, &counts, &tile_paths[1..]).unwrap_err();
        assert!(
            err.to_string().contains("do not make one triangulation"),
            "{err}"
        );
        // Only the tiles and the index: no temporary file is left.
        assert_eq!(
            std::fs::read_dir(&out).unwrap().count(),
            summary.tiles.len() + 1,
            "{name}: files left in the output"
        );
    }
}

#[test]
fn a_bad_input_fails_prepare_and_leaves_no_job() {
    let dir = tempfile::tempdir().unwrap();
    let good = write_inputs(dir.path(), &tingrow_gen::uniform(500, 3), 1);
    let bad = dir.path().join("bad.csv");
    std::fs::write(&bad, "x,y\n1,2\n3,oops\n").unwrap();
    let jobdir = dir.path().join("job");
    let inputs = [good[0].clone(), bad];
    let err = job::prepare(
        &inputs,
        &ReadOptions::default(),
        &options(0.5),
        &jobdir,
        &tingrow::NoControl,
    )
    .unwrap_err();
    assert!(err.to_string().contains("bad.csv"), "{err}");
    assert!(!jobdir.exists());
    // A tile of a job that does not exist: an error naming the job file.
    let err = job::run_tile(&jobdir, 0, 0, dir.path()).unwrap_err();
    assert!(err.to_string().contains("job.json"), "{err}");
    // No tile size: refused.
    let err = job::prepare(
        &good,
        &ReadOptions::default(),
        &StreamOptions::default(),
        &jobdir,
        &tingrow::NoControl,
    )
    .unwrap_err();
    assert!(err.to_string().contains("tile size"), "{err}");
}

#[test]
fn a_crs_given_for_the_output_reaches_the_staged_tiles() {
    let dir = tempfile::tempdir().unwrap();
    let paths = write_inputs(dir.path(), &tingrow_gen::lidar_tile(2_000, 15), 2);
    let crs = tingrow_io::Crs::from_epsg(28992);
    let options = options(500.0).crs(Some(crs.clone()));
    let read = ReadOptions::default();
    let jobdir = dir.path().join("job");
    job::plan(&paths, &read, &options, &jobdir, &tingrow::NoControl).unwrap();
    for k in 0..paths.len() {
        job::bucket_part(&jobdir, k, &read, &tingrow::NoControl).unwrap();
    }
    let prepared = job::merge(&jobdir).unwrap();
    let out = dir.path().join("out");
    let results: Vec<TileResult> = prepared
        .tiles
        .iter()
        .map(|&(c, r)| job::run_tile(&jobdir, c, r, &out).unwrap())
        .collect();
    let index = job::finish(&jobdir, &out, &results).unwrap();
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(index).unwrap()).unwrap();
    assert_eq!(v["crs"]["epsg"], 28992, "{v}");
}
