//! End-to-end tests of the TIN-to-terrain commands and the GIS interop fixes: GeoPackage
//! output read by GDAL (pyogrio) and SQLite, contours against matplotlib's tricontour, mesh
//! inputs, several inputs, `check --subset` on trimmed TINs, `-o -`, CSV edge cases, class
//! names, and one-line errors that leave no file.

mod common;

use std::path::Path;

use common::{interop, listing, s, sample, stats_json, tingrow};

fn triangles_of(stats: &str) -> u64 {
    let v: serde_json::Value = serde_json::from_str(stats).expect("stats json");
    v["triangles_written"].as_u64().expect("count")
}

/// The options of the ground TIN the README shows: class ground, lowest z, edges up to 2 m.
const GROUND: [&str; 6] = [
    "--class",
    "ground",
    "--duplicates",
    "lowest",
    "--max-edge",
    "2",
];

/// `tingrow COMMAND INPUT <GROUND> ARGS...`, which must succeed.
fn ground(command: &str, input: &Path, args: &[&str]) -> common::Run {
    let all: Vec<&str> = [command, s(input)]
        .into_iter()
        .chain(GROUND)
        .chain(args.iter().copied())
        .collect();
    tingrow(&all).ok()
}

#[test]
fn geopackage_tin_is_read_by_gdal_and_sqlite_and_round_trips() {
    let dir = tempfile::tempdir().expect("tempdir");
    let laz = sample("lidar_delft_small/small.laz");
    let p = |n: &str| dir.path().join(n);
    let run = ground(
        "triangulate",
        &laz,
        &["-o", s(&p("dtm.gpkg")), "--stats", "json"],
    );
    let n = triangles_of(&run.stdout);
    ground("triangulate", &laz, &["-o", s(&p("dtm.geojson")), "-q"]);
    interop(
        "check_gpkg.py",
        &[
            s(&p("dtm.gpkg")),
            "tin",
            "Polygon Z",
            &n.to_string(),
            "7415",
            s(&p("dtm.geojson")),
        ],
    );
    // Read back as a mesh input: converted as it is, the same triangles.
    let back = tingrow(&[
        "triangulate",
        s(&p("dtm.gpkg")),
        "-o",
        s(&p("back.geojson")),
        "--stats",
        "json",
    ])
    .ok();
    assert_eq!(triangles_of(&back.stdout), n);
    assert!(back.stderr.contains("mesh input"), "{}", back.stderr);
    interop(
        "check_gpkg.py",
        &[
            s(&p("dtm.gpkg")),
            "tin",
            "Polygon Z",
            &n.to_string(),
            "7415",
            s(&p("back.geojson")),
        ],
    );
    // A full TIN in a GeoPackage passes the full check; nothing temporary is left.
    tingrow(&["triangulate", s(&laz), "-o", s(&p("all.gpkg")), "-q"]).ok();
    tingrow(&["check", s(&laz), s(&p("all.gpkg"))]).ok();
    assert!(listing(dir.path()).iter().all(|n| !n.starts_with('.')));
}

#[test]
fn a_tin_without_crs_gets_the_undefined_cartesian_srs() {
    let dir = tempfile::tempdir().expect("tempdir");
    let csv = sample("delaunator_fixtures/ukraine.csv");
    let gpkg = dir.path().join("uk.gpkg");
    tingrow(&["triangulate", s(&csv), "-o", s(&gpkg), "-q"]).ok();
    interop(
        "check_gpkg.py",
        &[s(&gpkg), "tin", "Polygon Z", "1711", "-"],
    );
    // --crs sets it.
    tingrow(&[
        "triangulate",
        s(&csv),
        "--crs",
        "EPSG:28992",
        "-o",
        s(&gpkg),
        "-q",
    ])
    .ok();
    interop(
        "check_gpkg.py",
        &[s(&gpkg), "tin", "Polygon Z", "1711", "28992"],
    );
}

#[test]
fn trimmed_tins_pass_check_subset_and_other_triangles_do_not() {
    let dir = tempfile::tempdir().expect("tempdir");
    let laz = sample("lidar_delft_small/small.laz");
    let ply = dir.path().join("dtm.ply");
    tingrow(&[
        "triangulate",
        s(&laz),
        "--class",
        "2",
        "--max-edge",
        "1.5",
        "-o",
        s(&ply),
        "-q",
    ])
    .ok();
    let full = tingrow(&["check", s(&laz), s(&ply), "--class", "2"]);
    assert_eq!(full.code, 3, "a trimmed TIN is not the whole triangulation");
    let sub = tingrow(&[
        "check",
        s(&laz),
        s(&ply),
        "--class",
        "2",
        "--subset",
        "--format",
        "json",
    ])
    .ok();
    let v: serde_json::Value = serde_json::from_str(&sub.stdout).expect("json");
    assert_eq!(v["valid"], true);
    assert_eq!(v["subset"], true);
    // A triangle that is not Delaunay: the square's other diagonal, and a triangle that
    // covers a point.
    let pts = dir.path().join("pts.csv");
    std::fs::write(&pts, "x,y\n0,0\n4,0\n4,3\n0,3.5\n1,1\n").expect("write");
    let mesh = dir.path().join("bad.csv");
    std::fs::write(&mesh, "a,b,c\n0,1,2\n").expect("write"); // (1,1) is inside its circle
    let bad = tingrow(&["check", s(&pts), s(&mesh), "--subset"]);
    assert_eq!(bad.code, 3, "{}\n{}", bad.stdout, bad.stderr);
    assert!(
        bad.stdout
            .contains("point 4 is inside the circumcircle of triangle 0"),
        "{}",
        bad.stdout
    );
    // Cocircular: of the two diagonals of a square exactly one is perturbed-Delaunay. The
    // full check accepts either (both are Delaunay triangulations); --subset accepts only the
    // one the engines make, since triangles of the two could otherwise be mixed.
    std::fs::write(&pts, "x,y\n0,0\n1,0\n1,1\n0,1\n").expect("write");
    let made = dir.path().join("made.csv");
    tingrow(&["triangulate", s(&pts), "-o", s(&made), "-q"]).ok();
    let made = std::fs::read_to_string(&made).expect("made");
    let mut passing = 0;
    for tris in ["0,1,2\n0,2,3\n", "0,1,3\n1,2,3\n"] {
        std::fs::write(&mesh, format!("a,b,c\n{tris}")).expect("write");
        tingrow(&["check", s(&pts), s(&mesh)]).ok();
        let r = tingrow(&["check", s(&pts), s(&mesh), "--subset"]);
        if r.code == 0 {
            passing += 1;
            let canon = |t: &str| {
                let mut v: Vec<Vec<u32>> = t
                    .lines()
                    .skip(1)
                    .map(|l| {
                        let mut k: Vec<u32> = l.split(',').map(|x| x.parse().unwrap()).collect();
                        k.sort();
                        k
                    })
                    .collect();
                v.sort();
                v
            };
            assert_eq!(
                canon(&format!("a,b,c\n{tris}")),
                canon(&made),
                "the engine's diagonal"
            );
        }
    }
    assert_eq!(passing, 1);
    std::fs::write(&mesh, "a,b,c\n0,1,2\n1,2,3\n").expect("write");
    assert_ne!(tingrow(&["check", s(&pts), s(&mesh), "--subset"]).code, 0);
    // A repeated triangle.
    std::fs::write(&pts, "x,y\n0,0\n4,0\n0,3\n").expect("write");
    std::fs::write(&mesh, "a,b,c\n0,1,2\n1,2,0\n").expect("write");
    let rep = tingrow(&["check", s(&pts), s(&mesh), "--subset"]);
    assert_eq!(rep.code, 3);
    assert!(
        rep.stdout.contains("are the same triangle"),
        "{}",
        rep.stdout
    );
}

#[test]
fn contours_match_matplotlib_tricontour_on_the_same_triangles() {
    let dir = tempfile::tempdir().expect("tempdir");
    let laz = sample("lidar_delft_small/small.laz");
    let p = |n: &str| dir.path().join(n);
    // The TIN once, as a PLY; the contours from that mesh (its triangles as they are) and
    // straight from the points, which must be the same lines. z is in mm, so a base of
    // 0.0005 keeps every vertex off the levels.
    ground("triangulate", &laz, &["-o", s(&p("dtm.ply")), "-q"]);
    let v = stats_json(&[
        "contours",
        s(&p("dtm.ply")),
        "--interval",
        "0.1",
        "--base",
        "0.0005",
        "-o",
        s(&p("c.gpkg")),
    ]);
    let lines = v["lines"].as_u64().expect("lines");
    assert!(
        lines > 50 && v["closed_lines"].as_u64().expect("closed") > 10,
        "{v}"
    );
    interop(
        "check_contours.py",
        &[s(&p("c.gpkg")), s(&p("dtm.ply")), "0.1", "0.0005"],
    );
    interop(
        "check_gpkg.py",
        &[
            s(&p("c.gpkg")),
            "contours",
            "LineString",
            &lines.to_string(),
            "7415",
        ],
    );
    ground(
        "contours",
        &laz,
        &[
            "--interval",
            "0.1",
            "--base",
            "0.0005",
            "-o",
            s(&p("c.geojson")),
            "-q",
        ],
    );
    interop(
        "check_contours.py",
        &[s(&p("c.geojson")), s(&p("dtm.ply")), "0.1", "0.0005"],
    );
    // GeoJSON to standard output is the same file.
    let out = tingrow(&[
        "contours",
        s(&p("dtm.ply")),
        "--interval",
        "0.1",
        "--base",
        "0.0005",
        "-o",
        "-",
        "-q",
    ])
    .ok();
    let file = std::fs::read_to_string(p("c.geojson")).expect("geojson");
    assert_eq!(out.stdout, file);
}

#[test]
fn contours_refuse_bad_options_in_one_line_and_leave_no_file() {
    let dir = tempfile::tempdir().expect("tempdir");
    let laz = sample("lidar_delft_small/small.laz");
    let out = dir.path().join("c.gpkg");
    for (args, needle) in [
        (vec!["--interval", "0"], "--interval"),
        (vec!["--interval", "-1"], "--interval"),
        (vec!["--interval", "1e-12"], "contour levels"),
        (
            vec!["--interval", "1", "--class", "grass"],
            "unknown class 'grass'",
        ),
    ] {
        let mut a = vec!["contours", s(&laz), "-o", s(&out)];
        a.extend(args);
        tingrow(&a).fails_with(needle);
    }
    let csv = dir.path().join("flat.csv");
    std::fs::write(&csv, "x,y\n0,0\n1,0\n0,1\n").expect("write");
    tingrow(&["contours", s(&csv), "--interval", "1", "-o", s(&out)]).fails_with("need z");
    tingrow(&[
        "contours",
        s(&laz),
        "--interval",
        "1",
        "-o",
        "-",
        "--format",
        "gpkg",
    ])
    .fails_with("standard output");
    assert!(
        listing(dir.path()).iter().all(|n| n == "flat.csv"),
        "{:?}",
        listing(dir.path())
    );
}

#[test]
fn several_inputs_are_read_in_order_and_mixed_crs_refused() {
    let dir = tempfile::tempdir().expect("tempdir");
    let p = |n: &str| dir.path().join(n);
    std::fs::write(p("a.csv"), "x,y,z\n0,0,1\n4,0,2\n").expect("write");
    std::fs::write(p("b.csv"), "x,y,z\n0,3,3\n4,3,4\n2,1,5\n").expect("write");
    std::fs::write(p("all.csv"), "x,y,z\n0,0,1\n4,0,2\n0,3,3\n4,3,4\n2,1,5\n").expect("write");
    tingrow(&[
        "triangulate",
        s(&p("a.csv")),
        s(&p("b.csv")),
        "-o",
        s(&p("ab.csv")),
        "-q",
    ])
    .ok();
    tingrow(&[
        "triangulate",
        s(&p("all.csv")),
        "-o",
        s(&p("one.csv")),
        "-q",
    ])
    .ok();
    // Index CSVs refer to rows of the concatenation: identical.
    assert_eq!(
        std::fs::read(p("ab.csv")).unwrap(),
        std::fs::read(p("one.csv")).unwrap()
    );
    tingrow(&["check", s(&p("a.csv")), s(&p("b.csv")), s(&p("ab.csv"))]).ok();
    // Two CRSs.
    let laz = sample("lidar_delft_small/small.laz");
    tingrow(&["generate", "-o", s(&p("rd.las")), "--n", "100", "-q"]).ok(); // EPSG:28992
    tingrow(&[
        "triangulate",
        s(&laz),
        s(&p("rd.las")),
        "-o",
        s(&p("x.ply")),
    ])
    .fails_with("mixed CRSs");
    // Points and a mesh together.
    tingrow(&["triangulate", s(&p("all.csv")), "-o", s(&p("m.ply")), "-q"]).ok();
    tingrow(&[
        "triangulate",
        s(&p("all.csv")),
        s(&p("m.ply")),
        "-o",
        s(&p("y.ply")),
    ])
    .fails_with("is a mesh");
    assert!(!p("x.ply").exists() && !p("y.ply").exists());
}

#[test]
fn standard_output_for_streaming_formats_and_a_clear_error_for_the_others() {
    let dir = tempfile::tempdir().expect("tempdir");
    let laz = sample("lidar_delft_small/small.laz");
    for format in ["ply", "obj", "off", "geojson", "csv"] {
        let file = dir.path().join(format!("t.{format}"));
        tingrow(&["triangulate", s(&laz), "--class", "2", "-o", s(&file), "-q"]).ok();
        let out = std::process::Command::new(common::bin())
            .args([
                "triangulate",
                s(&laz),
                "--class",
                "2",
                "--format",
                format,
                "-o",
                "-",
                "--stats",
                "json",
            ])
            .output()
            .expect("run");
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let mut want = std::fs::read(&file).expect("file");
        if format == "obj" {
            // The OBJ is the same; its .prj has nowhere to go on a stream.
            assert!(dir.path().join("t.prj").is_file());
        }
        assert_eq!(out.stdout.len(), want.len(), "{format}");
        assert!(
            out.stdout == std::mem::take(&mut want),
            "{format}: stdout differs from the file"
        );
        // The statistics went to stderr, as JSON, before the summary line.
        let err = String::from_utf8_lossy(&out.stderr);
        let json_end = err.rfind('}').expect("stats on stderr");
        let v: serde_json::Value = serde_json::from_str(&err[..=json_end]).expect("json on stderr");
        assert_eq!(v["format"], format);
    }
    assert!(!dir.path().join("-").exists() && !std::path::Path::new("-").exists());
    tingrow(&["triangulate", s(&laz), "--format", "gpkg", "-o", "-"])
        .fails_with("cannot be written to standard output");
    tingrow(&["triangulate", s(&laz), "--format", "triangle", "-o", "-"])
        .fails_with("cannot be written to standard output");
    tingrow(&["triangulate", s(&laz), "-o", "-"]).fails_with("give --format");
}

#[test]
fn csv_quoting_cloudcompare_headers_and_class_names() {
    let dir = tempfile::tempdir().expect("tempdir");
    let p = |n: &str| dir.path().join(n);
    // RFC 4180: quoted fields hold commas and doubled quotes.
    std::fs::write(
        p("q.csv"),
        "id,name,x,y,z\n1,\"Smith, J.\",0,0,1\n2,\"a \"\"quoted\"\" name\",4,0,2\n3,\"x,y,z\",0,3,3\n4,plain,4,3,4\n",
    )
    .expect("write");
    let info = tingrow(&["info", s(&p("q.csv")), "--format", "json", "-q"]).ok();
    let v: serde_json::Value = serde_json::from_str(&info.stdout).expect("json");
    assert_eq!(v["points"], 4, "{v}");
    tingrow(&["triangulate", s(&p("q.csv")), "-o", s(&p("q.ply")), "-q"]).ok();
    tingrow(&["check", s(&p("q.csv")), s(&p("q.ply"))]).ok();
    // CloudCompare's `//X,Y,Z,...` header is a header: --class works on it, by name or code.
    std::fs::write(
        p("cc.txt"),
        "//X,Y,Z,Intensity,Classification\n0,0,1,10,2\n4,0,2,11,2\n0,3,3,12,2\n4,3,4,13,6\n2,1,5,14,2\n",
    )
    .expect("write");
    let class_points = |class: &str, out: &str| {
        stats_json(&[
            "triangulate",
            s(&p("cc.txt")),
            "--class",
            class,
            "-o",
            s(&p(out)),
        ])["points"]
            .clone()
    };
    assert_eq!(class_points("ground", "g1.csv"), 4);
    assert_eq!(class_points("2", "g2.csv"), 4);
    assert_eq!(
        std::fs::read(p("g1.csv")).unwrap(),
        std::fs::read(p("g2.csv")).unwrap()
    );
    assert_eq!(class_points("ground,building", "g3.csv"), 5);
    tingrow(&[
        "triangulate",
        s(&p("cc.txt")),
        "--class",
        "grass",
        "-o",
        s(&p("g4.csv")),
    ])
    .fails_with("unknown class 'grass'");
    // A bad 20 MB field is quoted at most 64 characters.
    let mut big = String::from("x,y,z\n0,0,0\n1,0,0\n");
    big.push_str(&"7".repeat(20_000_000));
    big.push_str("x,1,1\n");
    std::fs::write(p("big.csv"), big).expect("write");
    let r = tingrow(&["triangulate", s(&p("big.csv")), "-o", s(&p("big.ply"))])
        .fails_with("is not a number");
    assert!(r.stderr.len() < 300, "{} bytes of error", r.stderr.len());
    assert!(
        r.stderr.contains(&format!("'{} ...", "7".repeat(64))),
        "{}",
        r.stderr
    );
    assert!(r.stderr.contains("line 4"), "{}", r.stderr);
    assert!(!p("big.ply").exists() && !p("g4.csv").exists());
}

#[test]
fn an_epsg_only_crs_gets_a_prj() {
    let dir = tempfile::tempdir().expect("tempdir");
    let csv = sample("delaunator_fixtures/ukraine.csv");
    let obj = dir.path().join("uk.obj");
    tingrow(&[
        "triangulate",
        s(&csv),
        "--crs",
        "EPSG:28992",
        "-o",
        s(&obj),
        "-q",
    ])
    .ok();
    let prj = std::fs::read_to_string(dir.path().join("uk.prj")).expect("a .prj");
    assert!(prj.starts_with("PROJCS[\"Amersfoort / RD New\""), "{prj}");
    assert!(prj.contains("AUTHORITY[\"EPSG\",\"28992\"]"));
    let bad = tingrow(&["triangulate", s(&csv), "--crs", "RD", "-o", s(&obj)]);
    assert_eq!(bad.code, 2, "a usage error");
    assert!(bad.stderr.contains("is not an EPSG code"), "{}", bad.stderr);
}
