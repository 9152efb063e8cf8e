//! `--breaklines`: constrained TINs of the real LiDAR sample from GeoJSON and GeoPackage
//! lines, validated exactly by `tingrow check --breaklines`; the marked edges read back by
//! independent readers (plyfile, GDAL); bad breakline files are one-line errors that leave no
//! file behind.

mod common;

use common::{interop, listing, s, sample, tingrow};

/// A polyline across the sample and a closed rectangle (a building footprint), with z.
const LINES: &str = r#"{"type":"FeatureCollection","features":[
{"type":"Feature","properties":{},"geometry":{"type":"LineString","coordinates":[[85702.0,447200.0,1.5],[85720.0,447230.0,1.5],[85738.0,447210.0,1.0]]}},
{"type":"Feature","properties":{},"geometry":{"type":"Polygon","coordinates":[[[85705.0,447235.0,2.0],[85715.0,447235.0,2.0],[85715.0,447241.0,2.0],[85705.0,447241.0,2.0],[85705.0,447235.0,2.0]]]}}
]}"#;

#[test]
fn a_constrained_tin_of_the_sample_validates_and_marks_its_edges() {
    let dir = tempfile::tempdir().expect("tempdir");
    let laz = sample("lidar_delft_small/small.laz");
    let lines = dir.path().join("lines.geojson");
    std::fs::write(&lines, LINES).expect("write");
    let ply = dir.path().join("cdt.ply");
    let gpkg = dir.path().join("cdt.gpkg");
    for out in [&ply, &gpkg] {
        let run = tingrow(&[
            "triangulate",
            s(&laz),
            "--class",
            "ground",
            "--duplicates",
            "lowest",
            "--breaklines",
            s(&lines),
            "-o",
            s(out),
        ])
        .ok();
        assert!(
            run.stderr.contains("2 breaklines (6 segments"),
            "{}",
            run.stderr
        );
        let check = tingrow(&[
            "check",
            s(&laz),
            s(out),
            "--class",
            "ground",
            "--breaklines",
            s(&lines),
        ])
        .ok();
        assert!(
            check
                .stderr
                .contains("valid constrained Delaunay triangulation"),
            "{}",
            check.stderr
        );
    }
    interop("check_breaklines.py", &[s(&ply), s(&gpkg), s(&lines), "6"]);

    // Mutation check: the CDT checked against other breaklines (the rectangle moved) is
    // rejected: its constraints are no union of edges.
    let moved = dir.path().join("moved.geojson");
    std::fs::write(&moved, LINES.replace("85705.0", "85706.5")).expect("write");
    let run = tingrow(&[
        "check",
        s(&laz),
        s(&ply),
        "--class",
        "ground",
        "--breaklines",
        s(&moved),
    ]);
    assert_eq!(run.code, 3, "{}\n{}", run.stdout, run.stderr);

    // DEM and contours follow the constrained TIN; natural neighbours need the plain one.
    let dem = dir.path().join("dem.tif");
    tingrow(&[
        "dem",
        s(&laz),
        "--class",
        "ground",
        "--duplicates",
        "lowest",
        "--resolution",
        "0.5",
        "--breaklines",
        s(&lines),
        "-o",
        s(&dem),
    ])
    .ok();
    assert!(dem.is_file());
    tingrow(&[
        "dem",
        s(&laz),
        "--class",
        "ground",
        "--method",
        "natural",
        "--resolution",
        "0.5",
        "--breaklines",
        s(&lines),
        "-o",
        s(&dir.path().join("natural.tif")),
    ])
    .fails_with("natural-neighbour");
    let contours = dir.path().join("contours.gpkg");
    tingrow(&[
        "contours",
        s(&laz),
        "--class",
        "ground",
        "--duplicates",
        "lowest",
        "--interval",
        "0.25",
        "--breaklines",
        s(&lines),
        "-o",
        s(&contours),
    ])
    .ok();

    // Contour lines as GeoPackage breaklines (2-D LineStrings, z from the points' TIN): they
    // cross the TIN's triangles everywhere, never each other.
    let plain_contours = dir.path().join("plain_contours.gpkg");
    tingrow(&[
        "contours",
        s(&laz),
        "--class",
        "ground",
        "--duplicates",
        "lowest",
        "--interval",
        "0.5",
        "-o",
        s(&plain_contours),
    ])
    .ok();
    let cdt2 = dir.path().join("cdt2.ply");
    tingrow(&[
        "triangulate",
        s(&laz),
        "--class",
        "ground",
        "--duplicates",
        "lowest",
        "--breaklines",
        s(&plain_contours),
        "-o",
        s(&cdt2),
    ])
    .ok();
    tingrow(&[
        "check",
        s(&laz),
        s(&cdt2),
        "--class",
        "ground",
        "--breaklines",
        s(&plain_contours),
    ])
    .ok();
}

#[test]
fn bad_breakline_files_are_one_line_errors_and_write_nothing() {
    let dir = tempfile::tempdir().expect("tempdir");
    let laz = sample("lidar_delft_small/small.laz");
    let out = dir.path().join("out.ply");
    let cases = [
        (
            "point.geojson",
            r#"{"type":"FeatureCollection","features":[{"type":"Feature","geometry":{"type":"Point","coordinates":[85710,447220]}}]}"#,
            "unknown geometry Point",
        ),
        (
            "empty.geojson",
            r#"{"type":"FeatureCollection","features":[]}"#,
            "no lines",
        ),
        (
            "cross.geojson",
            r#"{"type":"FeatureCollection","features":[
              {"type":"Feature","geometry":{"type":"LineString","coordinates":[[85705,447205,1],[85730,447235,1]]}},
              {"type":"Feature","geometry":{"type":"LineString","coordinates":[[85705,447235,1],[85730,447205,1]]}}]}"#,
            "breaklines cross",
        ),
        ("broken.geojson", "{\"type\": ", "not JSON"),
        (
            "lines.txt",
            "0 0\n1 1\n",
            "breaklines are read from GeoJSON",
        ),
    ];
    for (name, text, needle) in cases {
        let lines = dir.path().join(name);
        std::fs::write(&lines, text).expect("write");
        tingrow(&[
            "triangulate",
            s(&laz),
            "--class",
            "ground",
            "--breaklines",
            s(&lines),
            "-o",
            s(&out),
        ])
        .fails_with(needle);
        assert!(!out.exists(), "{name}: a partial output was left");
    }
    let names = listing(dir.path());
    assert!(names.iter().all(|n| !n.starts_with("out")), "{names:?}");
}

/// Two roads crossing each other and the footprint away from a vertex: refused by default,
/// split with `--crossings split`; the TIN with its new vertices validates, and `dem` and
/// `contours` take the option too.
#[test]
fn crossing_breaklines_are_refused_or_split() {
    const CROSSING: &str = r#"{"type":"FeatureCollection","features":[
{"type":"Feature","properties":{},"geometry":{"type":"LineString","coordinates":[[85702.0,447200.0,1.5],[85738.0,447240.0,1.5]]}},
{"type":"Feature","properties":{},"geometry":{"type":"LineString","coordinates":[[85702.0,447240.0,1.0],[85738.3,447201.7,2.0]]}},
{"type":"Feature","properties":{},"geometry":{"type":"Polygon","coordinates":[[[85715.1,447215.0,2.0],[85725.0,447215.0,2.0],[85725.0,447225.3,2.0],[85715.1,447225.3,2.0],[85715.1,447215.0,2.0]]]}}
]}"#;
    let dir = tempfile::tempdir().expect("tempdir");
    let laz = sample("lidar_delft_small/small.laz");
    let lines = dir.path().join("crossing.geojson");
    std::fs::write(&lines, CROSSING).expect("write");
    let ply = dir.path().join("cdt.ply");
    let base = [
        "triangulate",
        s(&laz),
        "--class",
        "ground",
        "--duplicates",
        "lowest",
        "--breaklines",
        s(&lines),
        "-o",
        s(&ply),
    ];
    let refused = tingrow(&base);
    assert_ne!(refused.code, 0);
    assert!(
        refused.stderr.contains("constraints-cross"),
        "{}",
        refused.stderr
    );
    assert_eq!(
        refused.stderr.trim().lines().count(),
        1,
        "{}",
        refused.stderr
    );
    assert!(!ply.exists());
    let mut split = base.to_vec();
    split.extend(["--crossings", "split", "--stats", "json"]);
    let run = tingrow(&split).ok();
    // The two roads cross each other and the footprint twice each: 5 crossings.
    assert!(
        run.stderr.contains("5 crossings split (5 vertices added)"),
        "{}",
        run.stderr
    );
    let stats: serde_json::Value = serde_json::from_str(&run.stdout).expect("json");
    let schema = tingrow::Stats::schema();
    let Some(tingrow::StatValue::Record(group)) = schema.get("constraints") else {
        panic!("the core's schema has a constraints group")
    };
    let keys: std::collections::BTreeSet<&str> = group.names().collect();
    let got: std::collections::BTreeSet<&str> = stats["constraints"]
        .as_object()
        .expect("constraints group")
        .keys()
        .map(String::as_str)
        .collect();
    assert_eq!(keys, got);
    let c = &stats["constraints"];
    assert_eq!(c["crossings"], 5, "{c}");
    assert_eq!(c["added_vertices"], 5, "{c}");
    assert_eq!(c["segments"], 6, "{c}");
    assert_eq!(c["pieces"], 16, "{c}");
    assert!(c["edges_crossed"].as_u64().unwrap() > 0, "{c}");
    let check = |crossings: &str| {
        tingrow(&[
            "check",
            s(&laz),
            s(&ply),
            "--class",
            "ground",
            "--breaklines",
            s(&lines),
            "--crossings",
            crossings,
        ])
    };
    let ok = check("split").ok();
    assert!(
        ok.stderr
            .contains("valid constrained Delaunay triangulation"),
        "{}",
        ok.stderr
    );
    // Without the split the new vertices are no points: rejected.
    assert_ne!(check("error").code, 0);
    for (cmd, out, extra) in [
        ("dem", "dem.tif", ["--resolution", "0.5"]),
        ("contours", "contours.gpkg", ["--interval", "0.25"]),
    ] {
        let out = dir.path().join(out);
        let mut args = vec![cmd, s(&laz), "--class", "ground", "--duplicates", "lowest"];
        args.extend(extra);
        args.extend([
            "--breaklines",
            s(&lines),
            "--crossings",
            "split",
            "-o",
            s(&out),
        ]);
        tingrow(&args).ok();
        assert!(out.is_file());
    }
}

/// Shapefiles written by GDAL (pyogrio), an independent writer: PolyLineZ and PolygonZ give the
/// same constrained TIN as the same lines in GeoJSON (each validates against the other's lines); 2-D shapefiles validate
/// too; a Point shapefile, an empty one and one without its `.shx` or `.dbf` are one-line
/// errors that write nothing.
#[test]
fn shapefile_breaklines_from_gdal() {
    let dir = tempfile::tempdir().expect("tempdir");
    let laz = sample("lidar_delft_small/small.laz");
    let geojson = dir.path().join("lines.geojson");
    std::fs::write(&geojson, LINES).expect("write");
    let shp = dir.path().join("shp");
    std::fs::create_dir(&shp).expect("dir");
    interop("write_shapefiles.py", &[s(&geojson), s(&shp)]);
    let triangulate = |lines: &[&str], out: &std::path::Path| {
        let mut args = vec![
            "triangulate",
            s(&laz),
            "--class",
            "ground",
            "--duplicates",
            "lowest",
            "--breaklines",
        ];
        args.extend(lines);
        args.extend(["-o", s(out)]);
        tingrow(&args)
    };
    let from_json = dir.path().join("json.ply");
    triangulate(&[s(&geojson)], &from_json).ok();
    let (lines, rings) = (shp.join("lines.shp"), shp.join("rings.shp"));
    let from_shp = dir.path().join("shp.ply");
    let run = triangulate(&[s(&lines), s(&rings)], &from_shp).ok();
    assert!(
        run.stderr.contains("2 breaklines (6 segments"),
        "{}",
        run.stderr
    );
    let lines_shp = shp.join("lines.shp");
    // The same constraints (GDAL writes the rings clockwise, so the vertex order differs):
    // each TIN is the CDT of the other file's lines.
    for (tin, lines) in [(&from_shp, &geojson), (&from_json, &rings)] {
        let mut args = vec![
            "check",
            s(&laz),
            s(tin),
            "--class",
            "ground",
            "--breaklines",
            s(lines),
        ];
        if lines == &rings {
            args.push(s(&lines_shp));
        }
        tingrow(&args).ok();
    }
    let (lines2d, rings2d) = (shp.join("lines2d.shp"), shp.join("rings2d.shp"));
    let flat = dir.path().join("flat.ply");
    triangulate(&[s(&lines2d), s(&rings2d)], &flat).ok();
    tingrow(&[
        "check",
        s(&laz),
        s(&flat),
        "--class",
        "ground",
        "--breaklines",
        s(&lines2d),
        s(&rings2d),
    ])
    .ok();

    let out = dir.path().join("out.ply");
    std::fs::copy(&lines, dir.path().join("no_shx.shp")).expect("copy");
    std::fs::copy(shp.join("lines.dbf"), dir.path().join("no_shx.dbf")).expect("copy");
    std::fs::copy(&lines, dir.path().join("no_dbf.shp")).expect("copy");
    std::fs::copy(shp.join("lines.shx"), dir.path().join("no_dbf.shx")).expect("copy");
    for (path, needle) in [
        (shp.join("points.shp"), "unknown geometry Point"),
        (shp.join("empty.shp"), "no lines"),
        (dir.path().join("no_shx.shp"), "no_shx.shx"),
        (dir.path().join("no_dbf.shp"), "no_dbf.dbf"),
        (dir.path().join("absent.shp"), "absent.shp"),
    ] {
        let run = triangulate(&[s(&path)], &out);
        assert_ne!(run.code, 0, "{}", path.display());
        assert!(
            run.stderr.contains(needle),
            "{}: {}",
            path.display(),
            run.stderr
        );
        assert_eq!(run.stderr.trim().lines().count(), 1, "{}", run.stderr);
        assert!(
            !out.exists(),
            "{}: a partial output was left",
            path.display()
        );
    }
}

/// Triangles as sorted coordinate triples.
type Triangles = std::collections::BTreeSet<[(u64, u64); 3]>;
/// The z bits of every vertex, by location.
type Heights = std::collections::HashMap<(u64, u64), u64>;

/// The triangles of a mesh file as sorted coordinate triples, with the z of every vertex.
fn mesh_set(path: &std::path::Path) -> (Triangles, Heights) {
    let m = tingrow_io::read_mesh(path, None).expect("read mesh");
    let k = |v: u32| {
        let p = m.xy[v as usize];
        ((p[0] + 0.0).to_bits(), (p[1] + 0.0).to_bits())
    };
    let tris = m
        .triangles
        .chunks_exact(3)
        .map(|t| {
            let mut key = [k(t[0]), k(t[1]), k(t[2])];
            key.sort();
            key
        })
        .collect();
    let z = m.z.as_ref().expect("z");
    let zs = (0..m.xy.len() as u32)
        .map(|v| (k(v), z[v as usize].to_bits()))
        .collect();
    (tris, zs)
}

/// The streamed constrained TIN of the sample with its real (2-D) footprints and roads — one
/// mesh, automatic streaming and a tile folder — is the in-memory CDT: the same triangles and
/// the same z at every vertex (2-D line vertices interpolated on the points' TIN, bit for
/// bit), and it passes the exact constrained validator. The streaming validator still
/// refuses breaklines, with a message saying why.
#[test]
fn streamed_breaklines_give_the_in_memory_cdt() {
    let dir = tempfile::tempdir().expect("tempdir");
    let laz = sample("lidar_delft_small/small.laz");
    let footprints = sample("lidar_delft_small/footprints.geojson");
    let roads = sample("lidar_delft_small/roads.geojson");
    let common = |out: &str| {
        vec![
            "triangulate".to_string(),
            s(&laz).to_string(),
            "--class".into(),
            "ground".into(),
            "--duplicates".into(),
            "lowest".into(),
            "--breaklines".into(),
            s(&footprints).to_string(),
            s(&roads).to_string(),
            "-o".into(),
            out.to_string(),
        ]
    };
    let run = |args: Vec<String>| {
        let refs: Vec<&str> = args.iter().map(String::as_str).collect();
        tingrow(&refs).ok()
    };
    let memory = dir.path().join("memory.ply");
    run(common(s(&memory)));
    let (want, want_z) = mesh_set(&memory);
    assert!(want.len() > 1000);

    let streamed = dir.path().join("streamed.ply");
    let mut args = common(s(&streamed));
    args.extend(["--stream", "--memory-limit", "2MiB", "--chunk-points", "64"].map(String::from));
    let r = run(args);
    assert!(r.stderr.contains("breaklines ("), "{}", r.stderr);
    let auto = dir.path().join("auto.ply");
    let mut args = common(s(&auto));
    args.extend(["--memory-limit", "100KiB"].map(String::from));
    let r = run(args);
    assert!(
        r.stderr.contains("streamed: the in-memory peak"),
        "{}",
        r.stderr
    );
    for mesh in [&streamed, &auto] {
        let (got, got_z) = mesh_set(mesh);
        assert!(got == want, "{}: the in-memory CDT", mesh.display());
        assert!(got_z == want_z, "{}: the same z", mesh.display());
        tingrow(&[
            "check",
            s(&laz),
            s(mesh),
            "--class",
            "ground",
            "--breaklines",
            s(&footprints),
            s(&roads),
            "-q",
        ])
        .ok();
    }

    let tiles = dir.path().join("tiles");
    let mut args = common(&format!("{}/", tiles.display()));
    args.extend(["--tile-size", "10", "--chunk-points", "64"].map(String::from));
    run(args);
    let index: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(tiles.join("tiles.json")).expect("index"))
            .expect("json");
    let files = index["tiles"].as_array().expect("tiles");
    assert!(files.len() > 4, "{}", files.len());
    let mut union = std::collections::BTreeSet::new();
    let mut total = 0;
    for f in files {
        let (got, got_z) = mesh_set(&tiles.join(f["file"].as_str().expect("file")));
        total += got.len();
        union.extend(got);
        assert!(got_z.iter().all(|(k, z)| want_z[k] == *z), "seam z");
    }
    assert_eq!(total, union.len(), "a triangle in two tiles");
    assert!(union == want, "the tiles are the in-memory CDT");

    tingrow(&[
        "check",
        "--stream",
        s(&laz),
        s(&streamed),
        "--breaklines",
        s(&footprints),
    ])
    .fails_with("the streaming validator checks Delaunay TINs only");
}
