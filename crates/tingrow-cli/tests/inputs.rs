//! End-to-end tests of several INPUTs and mesh INPUTs across every command that reads points
//! (`triangulate`, `dem`, `contours`, `check`, `info`, `experiment --input`, `render
//! --points`): the points of several files are those of their concatenation, exact duplicates
//! across files follow the one `--duplicates` policy, mixed CRSs / z / kinds are refused in
//! one line with no file left, and a trimmed TIN given as a mesh INPUT rasterises to the DEM
//! of the same trim. Every TIN made here passes the exact checker (`tingrow check`).

mod common;

use std::path::{Path, PathBuf};

use common::{listing, s, sample, tingrow, Run};

/// Runs `tingrow` with owned arguments.
fn run(args: &[String]) -> Run {
    tingrow(&args.iter().map(String::as_str).collect::<Vec<_>>())
}

/// Owned arguments from string slices.
fn owned(args: &[&str]) -> Vec<String> {
    args.iter().map(|a| a.to_string()).collect()
}

/// `x,y,z` rows as a CSV file in `dir`.
fn csv(dir: &Path, name: &str, rows: &[[f64; 3]]) -> PathBuf {
    let mut text = String::from("x,y,z\n");
    for r in rows {
        text.push_str(&format!("{},{},{}\n", r[0], r[1], r[2]));
    }
    let path = dir.join(name);
    std::fs::write(&path, text).expect("write csv");
    path
}

/// Random points on a 1000 x 1000 lattice of 0.5 (so that exact duplicates can be made),
/// z a smooth function of x and y; a small deterministic generator (no test depends on it
/// being any particular sequence).
fn lattice_points(n: usize, seed: u64) -> Vec<[f64; 3]> {
    let mut state = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    let mut next = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 33) % 1000
    };
    (0..n)
        .map(|_| {
            let x = next() as f64 * 0.5;
            let y = next() as f64 * 0.5;
            [x, y, (x / 37.0).sin() * 10.0 + y * 0.02]
        })
        .collect()
}

/// The vertices (x, y, z) of a GeoJSON TIN, by (x, y) bits.
fn geojson_vertices(path: &Path) -> std::collections::HashMap<(u64, u64), f64> {
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).expect("read")).expect("json");
    let mut out = std::collections::HashMap::new();
    for f in v["features"].as_array().expect("features") {
        for c in f["geometry"]["coordinates"][0].as_array().expect("ring") {
            let c: Vec<f64> = c
                .as_array()
                .expect("position")
                .iter()
                .map(|x| x.as_f64().expect("number"))
                .collect();
            let old = out.insert((c[0].to_bits(), c[1].to_bits()), c[2]);
            assert!(old.is_none_or(|z| z == c[2]), "one z per vertex");
        }
    }
    out
}

#[test]
fn every_command_reads_several_inputs_as_their_concatenation() {
    let dir = tempfile::tempdir().expect("tempdir");
    let d = dir.path();
    let pts = lattice_points(600, 1);
    let a = csv(d, "a.csv", &pts[..250]);
    let b = csv(d, "b.csv", &pts[250..]);
    let all = csv(d, "all.csv", &pts);
    let (sa, sb, sall) = (s(&a), s(&b), s(&all));
    let p = |n: &str| d.join(n);
    let ps = |n: &str| d.join(n).to_str().expect("utf-8").to_string();

    // triangulate: the index CSV of the two files is that of the concatenation, and exact.
    for (inputs, out) in [(vec![sa, sb], "ab.csv"), (vec![sall], "all_tri.csv")] {
        let mut args = owned(&["triangulate"]);
        args.extend(owned(&inputs));
        args.extend([String::from("-o"), ps(out), "-q".into()]);
        run(&args).ok();
    }
    assert_eq!(
        std::fs::read(p("ab.csv")).unwrap(),
        std::fs::read(p("all_tri.csv")).unwrap()
    );
    tingrow(&["check", sa, sb, s(&p("ab.csv")), "-q"]).ok();
    tingrow(&["check", sall, s(&p("ab.csv")), "-q"]).ok();

    // dem: the same GeoTIFF, byte for byte.
    for (inputs, out) in [(vec![sa, sb], "ab.tif"), (vec![sall], "all.tif")] {
        let mut args = owned(&["dem"]);
        args.extend(owned(&inputs));
        args.extend(owned(&[
            "--resolution",
            "10",
            "--method",
            "natural",
            "-o",
            &ps(out),
            "-q",
        ]));
        run(&args).ok();
    }
    assert_eq!(
        std::fs::read(p("ab.tif")).unwrap(),
        std::fs::read(p("all.tif")).unwrap()
    );

    // contours: the same lines.
    for (inputs, out) in [(vec![sa, sb], "ab.geojson"), (vec![sall], "all.geojson")] {
        let mut args = owned(&["contours"]);
        args.extend(owned(&inputs));
        args.extend(owned(&["--interval", "2", "-o", &ps(out), "-q"]));
        run(&args).ok();
    }
    assert_eq!(
        std::fs::read(p("ab.geojson")).unwrap(),
        std::fs::read(p("all.geojson")).unwrap()
    );

    // info: the points, box and z range of both together.
    let info = |args: &[&str]| -> serde_json::Value {
        let mut all = vec!["info"];
        all.extend(args);
        all.extend(["--format", "json", "-q"]);
        serde_json::from_str(&tingrow(&all).ok().stdout).expect("json")
    };
    let (two, one) = (info(&[sa, sb]), info(&[sall]));
    assert_eq!(two["points"], 600);
    for k in ["points", "points_in_file", "bbox", "z_range", "format"] {
        assert_eq!(two[k], one[k], "{k}");
    }
    assert_eq!(two["files"], serde_json::json!([sa, sb]));

    // experiment: subsets of both files' points.
    let exp = |inputs: &[&str]| -> serde_json::Value {
        let mut args = vec!["experiment", "--input"];
        args.extend(inputs);
        args.extend(["--n", "300,600", "--format", "json", "-q"]);
        serde_json::from_str(&tingrow(&args).ok().stdout).expect("json")
    };
    let (e2, e1) = (exp(&[sa, sb]), exp(&[sall]));
    let rows = |v: &serde_json::Value| {
        v["rows"]
            .as_array()
            .map(|r| r.iter().map(|r| r["n_tri"].clone()).collect::<Vec<_>>())
    };
    assert!(rows(&e2).is_some_and(|r| r.len() == 2), "{e2}");
    assert_eq!(rows(&e2), rows(&e1));
    let too_many = tingrow(&["experiment", "--input", sa, "--n", "300"]);
    assert_eq!(
        too_many.code, 1,
        "a has only 250 points: {}",
        too_many.stderr
    );

    // render: an index CSV over the rows of both files.
    tingrow(&[
        "render",
        s(&p("ab.csv")),
        "--points",
        sa,
        sb,
        "-o",
        s(&p("ab.png")),
        "-q",
    ])
    .ok();
    assert!(std::fs::metadata(p("ab.png")).expect("png").len() > 1000);
    tingrow(&[
        "render",
        s(&p("ab.csv")),
        "--points",
        sa,
        "-o",
        s(&p("a.png")),
    ])
    .fails_with("out of range");
}

#[test]
fn exact_duplicates_across_files_follow_the_one_duplicates_policy() {
    let dir = tempfile::tempdir().expect("tempdir");
    let d = dir.path();
    let pts = lattice_points(400, 2);
    // b repeats every tenth point of a at another z (and a point of its own).
    let mut again: Vec<[f64; 3]> = pts
        .iter()
        .step_by(10)
        .map(|p| [p[0], p[1], p[2] + 5.0])
        .collect();
    again.push([600.0, 600.0, 1.0]);
    let lower: Vec<[f64; 3]> = pts
        .iter()
        .step_by(20)
        .map(|p| [p[0], p[1], p[2] - 5.0])
        .collect();
    let a = csv(d, "a.csv", &pts);
    let b = csv(d, "b.csv", &again);
    let c = csv(d, "c.csv", &lower);
    let inputs = [s(&a), s(&b), s(&c)];
    // The z each policy must keep, from the rows in file order.
    let mut rows: Vec<[f64; 3]> = pts.clone();
    rows.extend(&again);
    rows.extend(&lower);
    for policy in ["first", "last", "lowest", "highest"] {
        let out = d.join(format!("{policy}.geojson"));
        let mut args = vec!["triangulate"];
        args.extend(inputs);
        args.extend(["--duplicates", policy, "-o", s(&out), "-q"]);
        tingrow(&args).ok();
        let mut check = vec!["check"];
        check.extend(inputs);
        check.extend([s(&out), "-q"]);
        tingrow(&check).ok();
        let got = geojson_vertices(&out);
        let mut want: std::collections::HashMap<(u64, u64), f64> = Default::default();
        for r in &rows {
            let k = (r[0].to_bits(), r[1].to_bits());
            let z = r[2];
            match want.get(&k) {
                None => {
                    want.insert(k, z);
                }
                Some(&old) => {
                    let keep = match policy {
                        "first" => old,
                        "last" => z,
                        "lowest" => old.min(z),
                        _ => old.max(z),
                    };
                    want.insert(k, keep);
                }
            }
        }
        assert_eq!(got.len(), want.len(), "{policy}: one vertex per location");
        assert_eq!(got, want, "{policy}");
    }
}

#[test]
fn inputs_that_do_not_go_together_are_refused_in_one_line() {
    let dir = tempfile::tempdir().expect("tempdir");
    let d = dir.path().join("in");
    std::fs::create_dir(&d).expect("dir");
    let out = dir.path().join("out");
    std::fs::create_dir(&out).expect("dir");
    let pts = lattice_points(100, 3);
    let a = csv(&d, "a.csv", &pts);
    let xy_only = d.join("xy.csv");
    std::fs::write(&xy_only, "x,y\n1000,1000\n1001,1000\n1000,1001\n").expect("write");
    let laz = sample("lidar_delft_small/small.laz"); // EPSG:7415
    let rd = d.join("rd.las");
    tingrow(&["generate", "-o", s(&rd), "--n", "100", "-q"]).ok(); // EPSG:28992
    let mesh = d.join("a.ply");
    tingrow(&["triangulate", s(&a), "-o", s(&mesh), "-q"]).ok();
    let (x_ply, x_tif, x_gpkg, x_geojson) = (
        out.join("x.ply"),
        out.join("x.tif"),
        out.join("x.gpkg"),
        out.join("x.geojson"),
    );
    let o = |n: &str| match n {
        "x.ply" => x_ply.as_path(),
        "x.tif" => x_tif.as_path(),
        "x.gpkg" => x_gpkg.as_path(),
        _ => x_geojson.as_path(),
    };
    let long = "x".repeat(200);
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec!["triangulate", s(&laz), s(&rd), "-o", s(o("x.ply"))],
            "mixed CRSs",
        ),
        (
            vec![
                "dem",
                s(&laz),
                s(&rd),
                "--resolution",
                "1",
                "-o",
                s(o("x.tif")),
            ],
            "mixed CRSs",
        ),
        (
            vec![
                "contours",
                s(&rd),
                s(&laz),
                "--interval",
                "1",
                "-o",
                s(o("x.gpkg")),
            ],
            "mixed CRSs",
        ),
        (vec!["info", s(&laz), s(&rd)], "mixed CRSs"),
        (vec!["check", s(&laz), s(&rd), s(&mesh)], "mixed CRSs"),
        (
            vec!["triangulate", s(&a), s(&xy_only), "-o", s(o("x.ply"))],
            "has no z",
        ),
        (
            vec![
                "dem",
                s(&a),
                s(&mesh),
                "--resolution",
                "1",
                "-o",
                s(o("x.tif")),
            ],
            "is a mesh",
        ),
        (
            vec![
                "contours",
                s(&mesh),
                s(&a),
                "--interval",
                "1",
                "-o",
                s(o("x.geojson")),
            ],
            "is a mesh",
        ),
        (
            vec![
                "dem",
                s(&mesh),
                "--class",
                "ground",
                "--resolution",
                "1",
                "-o",
                s(o("x.tif")),
            ],
            "--class filters points",
        ),
        (
            vec![
                "dem",
                s(&laz),
                s(&laz),
                "--class",
                "snow",
                "--resolution",
                "1",
                "-o",
                s(o("x.tif")),
            ],
            "no point has class snow",
        ),
        (
            vec![
                "dem",
                s(&laz),
                "--class",
                "grund",
                "--resolution",
                "1",
                "-o",
                s(o("x.tif")),
            ],
            "unknown class 'grund'",
        ),
        (
            vec!["dem", s(&laz), "--resolution", "1", "-o", "-"],
            "cannot be written to standard output",
        ),
        (
            vec!["info", s(&laz), "--input-format", &long],
            "unknown format 'xxxx",
        ),
    ];
    for (args, needle) in cases {
        let run = tingrow(&args).fails_with(needle);
        assert!(run.stderr.len() < 600, "a short line: {}", run.stderr);
        // The mixed CRSs error names both files and both systems.
        if needle == "mixed CRSs" {
            assert!(run.stderr.contains("EPSG:7415") && run.stderr.contains("EPSG:28992"));
        }
    }
    assert!(listing(&out).is_empty(), "{:?}", listing(&out));
    // A file without a CRS takes the other's.
    let v: serde_json::Value = serde_json::from_str(
        &tingrow(&["info", s(&a), s(&rd), "--format", "json", "-q"])
            .ok()
            .stdout,
    )
    .expect("json");
    assert_eq!(v["crs"]["epsg"], 28992);
    assert_eq!(v["points"], 200);
}

#[test]
fn a_trimmed_tin_as_mesh_input_rasterises_like_the_same_trim_of_the_points() {
    let dir = tempfile::tempdir().expect("tempdir");
    let d = dir.path();
    let p = |n: &str| d.join(n);
    let laz = sample("lidar_delft_small/small.laz");
    let ground = ["--class", "ground", "--duplicates", "lowest"];
    // The trimmed TIN, in two mesh formats; it passes the exact subset check.
    let dtm_ply = p("dtm.ply");
    for out in ["dtm.ply", "dtm.gpkg"] {
        let out = p(out);
        let mut args = vec!["triangulate", s(&laz)];
        args.extend(ground);
        args.extend(["--max-edge", "1.5", "-o", s(&out), "-q"]);
        tingrow(&args).ok();
    }
    let mut check = vec!["check", s(&laz), s(&dtm_ply), "--subset", "-q"];
    check.extend(&ground[..2]);
    tingrow(&check).ok();
    for method in ["linear", "natural", "nearest"] {
        let mut args = vec!["dem", s(&laz)];
        args.extend(ground);
        let from_points = p(&format!("points_{method}.tif"));
        args.extend([
            "--max-edge",
            "1.5",
            "--resolution",
            "0.5",
            "--method",
            method,
            "-o",
            s(&from_points),
            "-q",
        ]);
        tingrow(&args).ok();
        for mesh in ["dtm.ply", "dtm.gpkg"] {
            let from_mesh = p(&format!("mesh_{method}_{mesh}.tif"));
            tingrow(&[
                "dem",
                s(&p(mesh)),
                "--resolution",
                "0.5",
                "--method",
                method,
                "-o",
                s(&from_mesh),
                "-q",
            ])
            .ok();
            assert_eq!(
                std::fs::read(&from_points).unwrap(),
                std::fs::read(&from_mesh).unwrap(),
                "{method} {mesh}"
            );
        }
    }
    // A mesh that is not part of the Delaunay triangulation of its vertices is refused; the
    // other diagonal of the same square is rasterised. Exactly one of the two passes the
    // exact subset check, and it is the one dem accepts.
    let square = "ply\nformat ascii 1.0\nelement vertex 4\nproperty double x\nproperty double y\n\
                  property double z\nelement face 2\nproperty list uchar int vertex_indices\n\
                  end_header\n0 0 0\n4 0 1\n4 3 2\n0 3.5 3\n";
    let mut accepted = 0;
    for (name, faces) in [
        ("d1.ply", "3 0 1 2\n3 0 2 3\n"),
        ("d2.ply", "3 0 1 3\n3 1 2 3\n"),
    ] {
        std::fs::write(p(name), format!("{square}{faces}")).expect("write");
        let out = p(&format!("{name}.tif"));
        let dem = tingrow(&["dem", s(&p(name)), "--resolution", "1", "-o", s(&out)]);
        let check = tingrow(&["check", s(&p(name)), s(&p(name)), "--subset"]);
        if dem.code == 0 {
            accepted += 1;
            assert_eq!(check.code, 0, "{}", check.stdout);
            assert!(out.is_file());
        } else {
            dem.fails_with("is not a triangle of the Delaunay triangulation");
            assert_eq!(check.code, 3, "{}", check.stdout);
            assert!(!out.exists());
        }
    }
    assert_eq!(accepted, 1);
}

#[test]
fn folders_and_quoted_patterns_are_their_files_sorted_by_name() {
    let dir = tempfile::tempdir().expect("tempdir");
    let d = dir.path();
    let tiles = d.join("tiles");
    std::fs::create_dir(&tiles).expect("mkdir");
    // Four 1 km tiles of a grid, written in an order that is not their names' order.
    for (c, r) in [(1, 1), (0, 0), (1, 0), (0, 1)] {
        let out = tiles.join(format!("{c}_{r}.laz"));
        let place = format!("{c},{r}");
        tingrow(&[
            "generate",
            "-o",
            s(&out),
            "--n",
            "3000",
            "--tile",
            &place,
            "-q",
        ])
        .ok();
    }
    std::fs::write(tiles.join("notes.txt"), "not a point file").expect("write");
    let names: Vec<PathBuf> = ["0_0", "0_1", "1_0", "1_1"]
        .iter()
        .map(|n| tiles.join(format!("{n}.laz")))
        .collect();
    let explicit = d.join("explicit.ply");
    let mut args = vec!["triangulate"];
    args.extend(names.iter().map(|p| s(p)));
    args.extend(["-o", s(&explicit), "-q"]);
    tingrow(&args).ok();
    let pattern = tiles.join("*.laz");
    for (input, name) in [(s(&tiles), "folder.ply"), (s(&pattern), "pattern.ply")] {
        let out = d.join(name);
        tingrow(&["triangulate", input, "-o", s(&out), "-q"]).ok();
        assert_eq!(
            std::fs::read(&out).expect("read"),
            std::fs::read(&explicit).expect("read"),
            "{input}: the same mesh as the files listed by name"
        );
        tingrow(&["check", input, s(&out), "-q"]).ok();
    }
    let info = tingrow(&["info", s(&tiles)]).ok();
    assert!(info.stderr.contains("(4 files)"), "{}", info.stderr);
    // A folder without LAS/LAZ files and a pattern without a match are one-line errors.
    let empty = d.join("empty");
    std::fs::create_dir(&empty).expect("mkdir");
    let out = d.join("never.ply");
    tingrow(&["triangulate", s(&empty), "-o", s(&out)]).fails_with("holds no .las or .laz file");
    let none = d.join("*.las");
    tingrow(&["triangulate", s(&none), "-o", s(&out)]).fails_with("no file matches this pattern");
    assert!(!out.exists());
    // Tiles placed in a grid: --tile shifts by whole kilometres and gives each tile its own points.
    let x_range = |p: &Path| -> [f64; 2] {
        let text = tingrow(&["info", s(p)]).ok().stdout;
        let line = text.lines().find(|l| l.starts_with('x')).expect("x line");
        let v: Vec<f64> = line
            .split_whitespace()
            .filter_map(|w| w.parse().ok())
            .collect();
        [v[0], v[1]]
    };
    let (a, b) = (x_range(&names[0]), x_range(&names[2]));
    assert!(a[0] >= 85_000.0 && a[1] <= 86_000.0, "{a:?}");
    assert!(b[0] >= 86_000.0 && b[1] <= 87_000.0, "{b:?}");
    assert_ne!(a[0] + 1000.0, b[0], "each tile has its own points");
    tingrow(&[
        "generate",
        "-o",
        s(&out),
        "--distribution",
        "grid",
        "--tile",
        "1,0",
    ])
    .fails_with("only the 1 km tiles");
}

#[test]
fn streaming_a_folder_of_tiles_gives_the_in_memory_tin() {
    let dir = tempfile::tempdir().expect("tempdir");
    let d = dir.path();
    let tiles = d.join("tiles");
    std::fs::create_dir(&tiles).expect("mkdir");
    for (c, r) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
        let out = tiles.join(format!("{c}_{r}.laz"));
        let place = format!("{c},{r}");
        tingrow(&[
            "generate",
            "-o",
            s(&out),
            "--n",
            "4000",
            "--tile",
            &place,
            "-q",
        ])
        .ok();
    }
    let temp = d.join("temp");
    std::fs::create_dir(&temp).expect("mkdir");
    let streamed = d.join("streamed.ply");
    let run = tingrow(&[
        "triangulate",
        s(&tiles),
        "-o",
        s(&streamed),
        "--stream",
        "--memory-limit",
        "2MiB",
        "--temp-dir",
        s(&temp),
        "--chunk-points",
        "256",
    ])
    .ok();
    assert!(run.stderr.contains("streamed"), "{}", run.stderr);
    assert!(
        listing(&temp).is_empty(),
        "chunk files left: {:?}",
        listing(&temp)
    );
    // The exact validator: the streamed mesh is the Delaunay triangulation of the tiles.
    tingrow(&["check", s(&tiles), s(&streamed), "-q"]).ok();
    // Without --stream, a limit below the estimated in-memory peak streams by itself.
    let auto = d.join("auto.ply");
    let run = tingrow(&[
        "triangulate",
        s(&tiles),
        "-o",
        s(&auto),
        "--memory-limit",
        "1MiB",
    ])
    .ok();
    assert!(
        run.stderr.contains("streamed: the in-memory peak"),
        "{}",
        run.stderr
    );
    tingrow(&["check", s(&tiles), s(&auto), "-q"]).ok();
    // Tiles of 500 m: one PLY each and tiles.json; the union is checked as one subset each.
    let out = d.join("tin");
    let pattern = tiles.join("*.laz");
    let dir_arg = format!("{}/", out.display());
    tingrow(&[
        "triangulate",
        s(&pattern),
        "--tile-size",
        "500",
        "-o",
        &dir_arg,
        "-q",
    ])
    .ok();
    let index: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("tiles.json")).expect("index"))
            .expect("json");
    assert_eq!(index["tile_size"].as_f64(), Some(500.0));
    assert_eq!(index["crs"]["epsg"].as_u64(), Some(28992));
    let files = index["tiles"].as_array().expect("tiles");
    assert_eq!(files.len(), 16);
    let mut total = 0;
    for f in files {
        let path = out.join(f["file"].as_str().expect("file"));
        tingrow(&["check", s(&tiles), s(&path), "--subset", "-q"]).ok();
        total += f["triangles"].as_u64().expect("count");
    }
    assert_eq!(Some(total), index["triangles"].as_u64());
    // The streaming validator, in bounded memory, on the one mesh and on the tile folder.
    for mesh in [&streamed, &out] {
        tingrow(&[
            "check",
            "--stream",
            s(&tiles),
            s(mesh),
            "--memory-limit",
            "2MiB",
            "-q",
        ])
        .ok();
    }
    // ... and it refuses a mesh of other points (exit 3).
    let other = d.join("other.ply");
    tingrow(&[
        "triangulate",
        s(&tiles.join("0_0.laz")),
        "-o",
        s(&other),
        "-q",
    ])
    .ok();
    let wrong = tingrow(&["check", "--stream", s(&tiles), s(&other), "-q"]);
    assert_eq!(wrong.code, 3, "{}", wrong.stdout);
    // Streaming writes PLY files only; a folder needs --tile-size.
    let bad = d.join("never.geojson");
    tingrow(&["triangulate", s(&tiles), "-o", s(&bad), "--stream"]).fails_with("binary PLY");
    tingrow(&[
        "triangulate",
        s(&tiles),
        "-o",
        &format!("{}/", d.join("x").display()),
        "--stream",
    ])
    .fails_with("give --tile-size");
    assert!(!bad.exists());
}
