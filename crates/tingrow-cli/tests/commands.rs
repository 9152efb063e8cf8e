//! End-to-end tests of every command on the repository's samples and on files the tests
//! write. Every mesh a test makes is validated with the exact checker (`tingrow check`, which
//! calls `tingrow::check`).

mod common;

use std::collections::BTreeSet;
use std::path::Path;

use common::{s, sample, stats_json, tingrow, tingrow_in, workspace};

fn canonical(triangles: &[u32], xy: &[[f64; 2]]) -> BTreeSet<[(u64, u64); 3]> {
    // Triangles as coordinate triples, rotation-normalised: comparable across vertex orders.
    triangles
        .chunks_exact(3)
        .map(|t| {
            let k = |v: u32| (xy[v as usize][0].to_bits(), xy[v as usize][1].to_bits());
            let c = [k(t[0]), k(t[1]), k(t[2])];
            let m = (0..3).min_by_key(|&i| c[i]).expect("3");
            [c[m], c[(m + 1) % 3], c[(m + 2) % 3]]
        })
        .collect()
}

#[test]
fn version_and_help_with_examples_on_every_command() {
    let v = tingrow(&["--version"]).ok();
    assert_eq!(
        v.stdout.trim(),
        format!("tingrow {}", env!("CARGO_PKG_VERSION"))
    );
    let top = tingrow(&["--help"]).ok();
    assert!(
        top.stdout.contains("Examples:") && top.stdout.contains("Exit codes"),
        "{}",
        top.stdout
    );
    for cmd in [
        "triangulate",
        "dem",
        "check",
        "contours",
        "render",
        "experiment",
        "demo",
        "generate",
        "info",
    ] {
        let h = tingrow(&[cmd, "--help"]).ok();
        assert!(
            h.stdout.contains("Examples:"),
            "{cmd} --help has no examples:\n{}",
            h.stdout
        );
        assert!(
            h.stdout.contains(&format!("tingrow {cmd}")),
            "{cmd} --help examples do not use the command"
        );
    }
    // A usage error is exit 2 with clap's message, not a panic.
    let bad = tingrow(&["triangulate"]);
    assert_eq!(bad.code, 2, "{}", bad.stderr);
    let bad = tingrow(&["triangulate", "a.csv", "-o", "b.ply", "--algorithm", "fast"]);
    assert_eq!(bad.code, 2);
    assert!(
        bad.stderr.contains("growth") && bad.stderr.contains("paper-c"),
        "{}",
        bad.stderr
    );
}

#[test]
fn real_lidar_to_every_format_and_each_passes_the_exact_check() {
    let dir = tempfile::tempdir().expect("tempdir");
    let laz = sample("lidar_delft_small/small.laz");
    for name in [
        "tin.ply",
        "tin.obj",
        "tin.off",
        "tin.geojson",
        "tin.node",
        "tin.csv",
        "tin.gpkg",
    ] {
        let out = dir.path().join(name);
        let run = tingrow(&["triangulate", s(&laz), "-o", s(&out)]).ok();
        assert!(
            run.stdout.is_empty(),
            "stdout must stay clean: {}",
            run.stdout
        );
        let lines: Vec<&str> = run.stderr.lines().collect();
        assert_eq!(lines.len(), 1, "{}", run.stderr);
        assert!(
            lines[0].contains("39,233 points") && lines[0].contains("78,430 triangles"),
            "{}",
            lines[0]
        );
        assert!(
            lines[0].contains("1 duplicate xy merged") && lines[0].contains("EPSG:7415"),
            "{}",
            lines[0]
        );
        let check = tingrow(&["check", s(&laz), s(&out)]);
        assert_eq!(check.code, 0, "{name}: {}\n{}", check.stdout, check.stderr);
        assert!(
            check
                .stdout
                .starts_with("valid Delaunay triangulation: 78430 triangles"),
            "{}",
            check.stdout
        );
    }
    assert!(dir.path().join("tin.ele").is_file());
    assert!(
        dir.path().join("tin.prj").is_file(),
        "OBJ gets its CRS in a .prj"
    );
    let prj = std::fs::read_to_string(dir.path().join("tin.prj")).expect("prj");
    assert!(prj.contains("Amersfoort / RD New + NAP height"));
    // The CRS travels in the PLY header and the GeoJSON member.
    let ply = std::fs::read(dir.path().join("tin.ply")).expect("ply");
    let header = String::from_utf8_lossy(&ply[..2000]);
    assert!(header.contains("comment crs EPSG:7415"), "{header}");
    assert!(
        header.contains("property uchar classification")
            && header.contains("property ushort intensity")
    );
    let gj = std::fs::read_to_string(dir.path().join("tin.geojson")).expect("geojson");
    assert!(gj.contains("urn:ogc:def:crs:EPSG::7415"));
    // No temporary files are left.
    assert!(common::listing(dir.path())
        .iter()
        .all(|n| !n.starts_with('.')));
}

#[test]
fn check_rejects_a_mesh_that_is_not_delaunay() {
    let dir = tempfile::tempdir().expect("tempdir");
    let csv = sample("delaunator_fixtures/ukraine.csv");
    let off = dir.path().join("uk.off");
    tingrow(&["triangulate", s(&csv), "-o", s(&off), "-q"]).ok();
    let mesh = tingrow_io::read_mesh(&off, None).expect("read");
    // Flip the diagonal of the first interior edge that has a convex quadrilateral: still a
    // triangulation, no longer Delaunay.
    let t = &mesh.triangles;
    let nt = t.len() / 3;
    let mut edited = None;
    'outer: for a in 0..nt {
        for b in a + 1..nt {
            for i in 0..3 {
                for j in 0..3 {
                    let (u, v) = (t[3 * a + i], t[3 * a + (i + 1) % 3]);
                    if t[3 * b + j] == v && t[3 * b + (j + 1) % 3] == u {
                        let p = t[3 * a + (i + 2) % 3];
                        let q = t[3 * b + (j + 2) % 3];
                        let orient = |a: u32, b: u32, c: u32| {
                            let (a, b, c) = (
                                mesh.xy[a as usize],
                                mesh.xy[b as usize],
                                mesh.xy[c as usize],
                            );
                            (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
                        };
                        if orient(p, q, v) > 1e-6 && orient(q, p, u) > 1e-6 {
                            let mut t2 = t.clone();
                            t2[3 * a..3 * a + 3].copy_from_slice(&[p, q, v]);
                            t2[3 * b..3 * b + 3].copy_from_slice(&[q, p, u]);
                            edited = Some(t2);
                            break 'outer;
                        }
                    }
                }
            }
        }
    }
    let t2 = edited.expect("a flippable edge");
    let mut text = format!("OFF\n{} {} 0\n", mesh.xy.len(), nt);
    for (p, z) in mesh.xy.iter().zip(mesh.z.as_ref().expect("z")) {
        text.push_str(&format!("{} {} {}\n", p[0], p[1], z));
    }
    for f in t2.chunks_exact(3) {
        text.push_str(&format!("3 {} {} {}\n", f[0], f[1], f[2]));
    }
    let flipped = dir.path().join("flipped.off");
    std::fs::write(&flipped, text).expect("write");
    let run = tingrow(&["check", s(&csv), s(&flipped)]);
    assert_eq!(run.code, 3, "{}\n{}", run.stdout, run.stderr);
    assert!(
        run.stdout.contains("not a Delaunay triangulation")
            && run.stdout.contains("not locally Delaunay"),
        "{}",
        run.stdout
    );
    // A mesh that misses a point fails too, naming the point.
    let mut text = std::fs::read_to_string(&off).expect("off");
    text = text.replacen(
        &format!("{} {} 0", mesh.xy.len(), nt),
        &format!("{} {} 0", mesh.xy.len(), nt - 1),
        1,
    );
    let cut: String = text
        .lines()
        .take(text.lines().count() - 1)
        .map(|l| format!("{l}\n"))
        .collect();
    let short = dir.path().join("short.off");
    std::fs::write(&short, cut).expect("write");
    let run = tingrow(&["check", s(&csv), s(&short), "--format", "json"]);
    assert_eq!(run.code, 3);
    let v: serde_json::Value = serde_json::from_str(&run.stdout).expect("json");
    assert_eq!(v["valid"], false);
    assert!(v["problem_count"].as_u64().expect("count") >= 1);
}

#[test]
fn quiet_silences_the_summary_and_stats_json_goes_to_stdout() {
    let dir = tempfile::tempdir().expect("tempdir");
    let laz = sample("lidar_delft_small/small.laz");
    let out = dir.path().join("tin.ply");
    let run = tingrow(&["triangulate", s(&laz), "-o", s(&out), "--quiet"]).ok();
    assert!(
        run.stderr.is_empty() && run.stdout.is_empty(),
        "{}{}",
        run.stdout,
        run.stderr
    );
    let run = tingrow(&[
        "triangulate",
        s(&laz),
        "-o",
        s(&out),
        "--stats",
        "json",
        "-q",
    ])
    .ok();
    let v: serde_json::Value = serde_json::from_str(&run.stdout).expect("stats are JSON");
    assert_eq!(v["points"], 39233);
    assert_eq!(v["vertices"], 39232);
    assert_eq!(v["duplicates"], 1);
    assert_eq!(v["triangles"], 78430);
    assert_eq!(v["hull_vertices"], 32);
    assert_eq!(v["algorithm"], "growth");
    assert_eq!(v["crs"]["epsg"], 7415);
    assert!(v["seconds"]["triangulate"].as_f64().expect("t") > 0.0);
}

/// The summary and `--stats json` name the engine that made the triangles when it is not
/// growth: two mm-rounded rows (nearly collinear hull runs) go to the second engine, points on
/// one circle to the convex engine; a LiDAR tile stays on growth. Every mesh passes the check.
#[test]
fn the_engine_that_made_the_triangles_is_reported() {
    let dir = tempfile::tempdir().expect("tempdir");
    for (kind, n, engine) in [
        ("two-rows-mm", "50000", "second-engine"),
        ("circle", "5000", "convex"),
        ("lidar", "20000", "growth"),
    ] {
        let pts = dir.path().join(format!("{kind}.csv"));
        let out = dir.path().join(format!("{kind}.ply"));
        tingrow(&[
            "generate",
            "-o",
            s(&pts),
            "--n",
            n,
            "--distribution",
            kind,
            "-q",
        ])
        .ok();
        let run = tingrow(&[
            "triangulate",
            s(&pts),
            "-o",
            s(&out),
            "--threads",
            "1",
            "--stats",
            "json",
        ])
        .ok();
        let v: serde_json::Value = serde_json::from_str(&run.stdout).expect("stats are JSON");
        assert_eq!(v["made_by"], engine, "{kind}");
        let named = run.stderr.contains(&format!("({engine})"));
        assert_eq!(named, engine != "growth", "{kind}: {}", run.stderr);
        tingrow(&["check", s(&pts), s(&out)]).ok();
    }
}

/// Checks that `json` carries every field of the core's record `schema` with the same nesting
/// and kind of value (`parallel` may be null: a one-thread run has none; so may `constraints`:
/// a run without breaklines has none, `tests/breaklines.rs` checks the group's fields).
fn assert_has_record(json: &serde_json::Value, schema: &tingrow::StatRecord, path: &str) {
    use tingrow::StatValue;
    for (name, want) in &schema.0 {
        let got = &json[name];
        let ok = match want {
            StatValue::Text(_) => got.is_string(),
            StatValue::Count(_) => got.is_u64(),
            StatValue::Integer(_) => got.is_i64(),
            StatValue::Seconds(_) => got.is_number(),
            StatValue::Absent => true,
            StatValue::Record(r) => {
                if !(got.is_null() && (name == "parallel" || name == "constraints")) {
                    assert!(got.is_object(), "{path}{name} is not an object: {got}");
                    assert_has_record(got, r, &format!("{path}{name}."));
                }
                true
            }
        };
        assert!(
            ok,
            "--stats json: {path}{name} is {got}, the core has {want:?}"
        );
    }
}

#[test]
fn stats_json_has_every_field_of_the_core_stats() {
    let dir = tempfile::tempdir().expect("tempdir");
    let pts = dir.path().join("pts.ply");
    let out = dir.path().join("tin.ply");
    // Enough points for the multi-core engine, so that `parallel` is reported too.
    let n = tingrow::PARALLEL_MIN_POINTS + 1000;
    tingrow(&[
        "generate",
        "--distribution",
        "uniform",
        "--n",
        &n.to_string(),
        "-o",
        s(&pts),
        "-q",
    ])
    .ok();
    let schema = tingrow::Stats::schema();
    for threads in ["1", "2"] {
        let v = stats_json(&["triangulate", s(&pts), "-o", s(&out), "--threads", threads]);
        assert_has_record(&v, &schema, "");
        assert_eq!(v["parallel"].is_null(), threads == "1", "{}", v["parallel"]);
        assert!(v["constraints"].is_null(), "{}", v["constraints"]);
        // The command's own members, as they were before the stats came from the core's record.
        for key in [
            "input",
            "inputs",
            "outputs",
            "format",
            "duplicate_policy",
            "points_in_file",
            "points",
            "filtered_out",
            "triangles_written",
            "triangles_dropped_by_max_edge",
            "max_edge",
            "crs",
        ] {
            assert!(v.get(key).is_some(), "--stats json has no {key}");
        }
        for key in ["read", "triangulate", "write"] {
            assert!(
                v["seconds"][key].is_number(),
                "--stats json has no seconds.{key}"
            );
        }
        assert_eq!(v["triangles"], v["triangles_written"]);
        assert_eq!(v["input_points"], n);
    }
}

#[test]
fn duplicate_policies_choose_the_z_of_a_repeated_point() {
    let dir = tempfile::tempdir().expect("tempdir");
    let csv = dir.path().join("dups.csv");
    std::fs::write(
        &csv,
        "x,y,z\n0,0,1\n4,0,1\n0,4,1\n4,4,5\n4,4,9\n4,4,7\n2,1,1\n",
    )
    .expect("write");
    for (policy, z) in [
        ("first", 5.0),
        ("last", 7.0),
        ("highest", 9.0),
        ("lowest", 5.0),
    ] {
        let out = dir.path().join(format!("{policy}.off"));
        let run = tingrow(&[
            "triangulate",
            s(&csv),
            "--duplicates",
            policy,
            "-o",
            s(&out),
        ])
        .ok();
        assert!(
            run.stderr.contains("2 duplicate xy merged"),
            "{}",
            run.stderr
        );
        tingrow(&["check", s(&csv), s(&out), "-q"]).ok();
        let mesh = tingrow_io::read_mesh(&out, None).expect("read");
        let i = mesh
            .xy
            .iter()
            .position(|p| *p == [4.0, 4.0])
            .expect("corner");
        assert_eq!(mesh.z.as_ref().expect("z")[i], z, "{policy}");
        assert_eq!(mesh.xy.len(), 5);
    }
    // highest/lowest need z.
    let xy = dir.path().join("xy.csv");
    std::fs::write(&xy, "x,y\n0,0\n1,0\n0,1\n").expect("write");
    tingrow(&[
        "triangulate",
        s(&xy),
        "--duplicates",
        "highest",
        "-o",
        s(&dir.path().join("x.ply")),
    ])
    .fails_with("has no z");
}

#[test]
fn max_edge_drops_long_triangles_and_class_keeps_ground() {
    let dir = tempfile::tempdir().expect("tempdir");
    let laz = sample("lidar_delft_small/small.laz");
    let ground = dir.path().join("ground.ply");
    let run = tingrow(&["triangulate", s(&laz), "--class", "2", "-o", s(&ground)]).ok();
    assert!(
        run.stderr.contains("18,392 points") && run.stderr.contains("20,841 not in class 2"),
        "{}",
        run.stderr
    );
    tingrow(&["check", s(&laz), s(&ground), "--class", "2", "-q"]).ok();
    let wrong = tingrow(&["check", s(&laz), s(&ground), "-q"]);
    assert_eq!(wrong.code, 3, "the ground TIN is not a TIN of all points");
    assert!(wrong.stdout.contains("is not a vertex of the mesh"));

    let cut = dir.path().join("cut.obj");
    let run = tingrow(&[
        "triangulate",
        s(&laz),
        "--class",
        "2",
        "--max-edge",
        "1.5",
        "-o",
        s(&cut),
    ])
    .ok();
    assert!(
        run.stderr.contains("dropped by --max-edge"),
        "{}",
        run.stderr
    );
    let full = tingrow_io::read_mesh(&ground, None).expect("read");
    let kept = tingrow_io::read_mesh(&cut, None).expect("read");
    assert!(
        kept.num_triangles() < full.num_triangles()
            && kept.num_triangles() > full.num_triangles() / 2
    );
    for t in kept.triangles.chunks_exact(3) {
        for k in 0..3 {
            let (p, q) = (kept.xy[t[k] as usize], kept.xy[t[(k + 1) % 3] as usize]);
            assert!(((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt() <= 1.5);
        }
    }
    // Every kept triangle is a triangle of the full TIN.
    let all = canonical(&full.triangles, &full.xy);
    assert!(canonical(&kept.triangles, &kept.xy).is_subset(&all));
    // A bad length is refused.
    tingrow(&["triangulate", s(&laz), "--max-edge=0", "-o", s(&cut)])
        .fails_with("--max-edge: 0 is not a positive length");
}

#[test]
fn the_four_algorithms_make_the_same_valid_triangulation() {
    let dir = tempfile::tempdir().expect("tempdir");
    for fixture in ["ukraine", "robustness1", "issue13", "issue43"] {
        let csv = sample(&format!("delaunator_fixtures/{fixture}.csv"));
        let mut sets = Vec::new();
        for alg in ["growth", "paper-a", "paper-b", "paper-c"] {
            let out = dir.path().join(format!("{fixture}-{alg}.csv"));
            let run = tingrow(&[
                "triangulate",
                s(&csv),
                "--algorithm",
                alg,
                "--threads",
                "2",
                "-o",
                s(&out),
            ])
            .ok();
            assert!(run.stderr.contains(alg), "{}", run.stderr);
            tingrow(&["check", s(&csv), s(&out), "-q"]).ok();
            let mesh = tingrow_io::read_mesh(&out, None).expect("read");
            let cloud = tingrow_io::read_points(&csv, &Default::default()).expect("points");
            sets.push(canonical(&mesh.triangles, &cloud.xy));
        }
        assert!(
            sets.windows(2).all(|w| w[0] == w[1]),
            "{fixture}: algorithms disagree"
        );
    }
}

#[test]
fn text_inputs_delimiters_headers_and_columns() {
    let dir = tempfile::tempdir().expect("tempdir");
    let pts = [
        [0.0, 0.0, 1.0],
        [3.0, 0.0, 2.0],
        [0.0, 2.0, 3.0],
        [3.0, 2.0, 4.0],
        [1.5, 0.7, 5.0],
    ];
    let files = [
        (
            "spaces.xyz",
            "# a comment\n".to_string()
                + &pts
                    .iter()
                    .map(|p| format!("{}   {}  {}\n", p[0], p[1], p[2]))
                    .collect::<String>(),
        ),
        (
            "semi.csv",
            "X;Y;Z\n".to_string()
                + &pts
                    .iter()
                    .map(|p| format!("{};{};{}\n", p[0], p[1], p[2]))
                    .collect::<String>(),
        ),
        (
            "tabs.txt",
            pts.iter()
                .map(|p| format!("{}\t{}\t{}\n", p[0], p[1], p[2]))
                .collect::<String>(),
        ),
        (
            "named.csv",
            "id,\"northing\",\"easting\",h\n".to_string()
                + &pts
                    .iter()
                    .enumerate()
                    .map(|(i, p)| format!("{i},{},{},{}\n", p[1], p[0], p[2]))
                    .collect::<String>(),
        ),
        (
            "crlf.csv",
            "x,y,z\r\n".to_string()
                + &pts
                    .iter()
                    .map(|p| format!("{},{},{}\r\n", p[0], p[1], p[2]))
                    .collect::<String>(),
        ),
    ];
    for (name, text) in &files {
        let p = dir.path().join(name);
        std::fs::write(&p, text).expect("write");
        let out = dir.path().join(format!("{name}.off"));
        tingrow(&["triangulate", s(&p), "-o", s(&out), "-q"]).ok();
        tingrow(&["check", s(&p), s(&out), "-q"]).ok();
        let mesh = tingrow_io::read_mesh(&out, None).expect("read");
        assert_eq!(mesh.num_triangles(), 4, "{name}");
        let mut got: Vec<[f64; 3]> = mesh
            .xy
            .iter()
            .zip(mesh.z.as_ref().expect("z"))
            .map(|(p, z)| [p[0], p[1], *z])
            .collect();
        got.sort_by(|a, b| a.partial_cmp(b).expect("finite"));
        let mut want = pts.to_vec();
        want.sort_by(|a, b| a.partial_cmp(b).expect("finite"));
        assert_eq!(got, want, "{name}: columns read wrong");
    }
    // Columns by number, and z from a named column.
    let p = dir.path().join("cols.csv");
    std::fs::write(
        &p,
        "a,b,c,d\n".to_string()
            + &pts
                .iter()
                .map(|q| format!("9,{},{},{}\n", q[0], q[1], q[2]))
                .collect::<String>(),
    )
    .expect("write");
    let out = dir.path().join("cols.off");
    tingrow(&[
        "triangulate",
        s(&p),
        "--columns",
        "2,3,d",
        "-o",
        s(&out),
        "-q",
    ])
    .ok();
    let mesh = tingrow_io::read_mesh(&out, None).expect("read");
    assert!(mesh.z.as_ref().expect("z").contains(&5.0));
    tingrow(&["triangulate", s(&p), "--columns", "2,3,nope", "-o", s(&out)])
        .fails_with("no column named 'nope'");
}

#[test]
fn ply_inputs_ascii_and_big_endian() {
    let dir = tempfile::tempdir().expect("tempdir");
    let pts = [
        [0.0f64, 0.0, 1.0],
        [3.0, 0.0, 2.0],
        [0.0, 2.0, 3.0],
        [3.0, 2.0, 4.0],
        [1.5, 0.7, 5.0],
    ];
    let ascii = dir.path().join("a.ply");
    let mut text = String::from("ply\nformat ascii 1.0\ncomment made by a test\nelement vertex 5\nproperty float x\nproperty float y\nproperty float z\nproperty uchar classification\nend_header\n");
    for p in &pts {
        text.push_str(&format!("{} {} {} 2\n", p[0], p[1], p[2]));
    }
    std::fs::write(&ascii, text).expect("write");
    let big = dir.path().join("b.ply");
    let mut bytes = b"ply\nformat binary_big_endian 1.0\nelement vertex 5\nproperty double x\nproperty double y\nproperty double z\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n".to_vec();
    for p in &pts {
        for v in p {
            bytes.extend_from_slice(&v.to_be_bytes());
        }
    }
    std::fs::write(&big, bytes).expect("write");
    for p in [&ascii, &big] {
        let out = dir.path().join("out.ply");
        tingrow(&["triangulate", s(p), "-o", s(&out), "-q"]).ok();
        tingrow(&["check", s(p), s(&out), "-q"]).ok();
        let mesh = tingrow_io::read_mesh(&out, None).expect("read");
        assert_eq!(mesh.num_triangles(), 4);
    }
    tingrow(&[
        "triangulate",
        s(&ascii),
        "--class",
        "2",
        "-o",
        s(&dir.path().join("c.ply")),
        "-q",
    ])
    .ok();
}

fn png_size(path: &Path) -> (u32, u32) {
    let b = std::fs::read(path).expect("png");
    assert_eq!(&b[..8], b"\x89PNG\r\n\x1a\n", "not a PNG");
    (
        u32::from_be_bytes(b[16..20].try_into().expect("4")),
        u32::from_be_bytes(b[20..24].try_into().expect("4")),
    )
}

#[test]
fn render_png_and_svg_of_a_tin() {
    let dir = tempfile::tempdir().expect("tempdir");
    let laz = sample("lidar_delft_small/small.laz");
    let ply = dir.path().join("tin.ply");
    tingrow(&["triangulate", s(&laz), "-o", s(&ply), "-q"]).ok();
    let png = dir.path().join("tin.png");
    let run = tingrow(&["render", s(&ply), "-o", s(&png), "--width", "900"]).ok();
    assert!(run.stderr.contains("78,430 triangles"), "{}", run.stderr);
    let (w, h) = png_size(&png);
    assert_eq!(w, 900);
    // 40.8 m x 48.2 m: the map is taller than wide; plus title and scale bar bands.
    assert!(h > w, "{w}x{h}");
    // A picture, not a blank: decode and count colours.
    let decoder = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(&png).expect("open"),
    ));
    let mut reader = decoder.read_info().expect("png header");
    let mut buf = vec![0; reader.output_buffer_size().expect("size")];
    reader.next_frame(&mut buf).expect("png data");
    let colours: BTreeSet<&[u8]> = buf.chunks_exact(3).collect();
    assert!(colours.len() > 1000, "only {} colours", colours.len());
    let svg = dir.path().join("tin.svg");
    tingrow(&["render", s(&ply), "-o", s(&svg), "--edges", "none", "-q"]).ok();
    let text = std::fs::read_to_string(&svg).expect("svg");
    assert!(text.starts_with("<svg") && text.trim_end().ends_with("</svg>"));
    assert!(
        text.contains("data:image/png;base64,")
            && text.contains("linearGradient")
            && text.contains("z (m)")
    );
    // An index CSV renders with the point file.
    let csv = dir.path().join("tin.csv");
    tingrow(&["triangulate", s(&laz), "-o", s(&csv), "-q"]).ok();
    tingrow(&[
        "render",
        s(&csv),
        "--points",
        s(&laz),
        "-o",
        s(&dir.path().join("csv.png")),
        "-q",
    ])
    .ok();
    tingrow(&["render", s(&csv), "-o", s(&dir.path().join("x.png"))])
        .fails_with("give the point file with --points");
}

#[test]
fn experiment_prints_table_one_in_three_formats() {
    let csv = tingrow(&[
        "experiment",
        "--n",
        "300,600",
        "--repeat",
        "1",
        "--format",
        "csv",
    ])
    .ok();
    let lines: Vec<&str> = csv.stdout.lines().collect();
    assert_eq!(
        lines[0],
        "n,n_tri,k_a,t_a_ms,k_b,t_b_ms,k_c,t_c_ms,rate,t_fast_ms"
    );
    assert_eq!(lines.len(), 3);
    for (line, n) in lines[1..].iter().zip([300usize, 600]) {
        let f: Vec<f64> = line
            .split(',')
            .map(|v| v.parse().expect("number"))
            .collect();
        assert_eq!(f[0] as usize, n);
        // Uniform points: 2n − 2 − h triangles with a small hull.
        assert!(
            f[1] as usize > 2 * n - 40 && (f[1] as usize) < 2 * n - 2,
            "{line}"
        );
        assert!(
            f[2] >= 1.0 && f[4] >= 1.0 && f[6] >= 1.0,
            "k values: {line}"
        );
        assert!(
            (f[8] - f[7] / f[3]).abs() <= 1e-3 * f[8].max(1.0) + 1e-3,
            "rate = t_c / t_a: {line}"
        );
    }
    assert!(
        csv.stderr.contains("validated exactly and identical"),
        "{}",
        csv.stderr
    );
    let json = tingrow(&[
        "experiment",
        "--n",
        "200",
        "--repeat",
        "1",
        "--format",
        "json",
        "-q",
    ])
    .ok();
    let v: serde_json::Value = serde_json::from_str(&json.stdout).expect("json");
    assert_eq!(v["rows"][0]["n"], 200);
    let md = tingrow(&[
        "experiment",
        "--n",
        "200",
        "--repeat",
        "1",
        "--input",
        s(&sample("lidar_delft_small/small.laz")),
        "-q",
    ])
    .ok();
    assert!(md.stdout.starts_with("| n | triangles |"), "{}", md.stdout);
    assert!(md
        .stdout
        .lines()
        .nth(2)
        .expect("row")
        .starts_with("| 200 |"));
}

#[test]
fn demo_writes_meshes_and_pictures_that_validate() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("demo-out");
    let run = tingrow_in(&workspace(), &["demo", "--out", s(&out)]).ok();
    assert!(
        run.stdout.contains("39,233 points") && run.stdout.contains("identical triangles: yes"),
        "{}",
        run.stdout
    );
    assert!(run.stdout.contains("exact check: valid Delaunay"));
    for f in [
        "surface.ply",
        "ground.ply",
        "ground.geojson",
        "ground_dem.tif",
        "surface.png",
        "ground.png",
        "dem.png",
        "ground.gpkg",
        "contours.gpkg",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    assert!(
        run.stdout.contains("contours  every 0.25 m"),
        "{}",
        run.stdout
    );
    // The demo's contours are those of its ground TIN, as matplotlib draws them (its z is in
    // mm, its levels at quarter metres: a vertex can sit on a level, so the check uses a
    // written copy at a base off the millimetre grid).
    tingrow(&[
        "contours",
        s(&out.join("ground.gpkg")),
        "--interval",
        "0.25",
        "--base",
        "0.0005",
        "-o",
        s(&dir.path().join("c.gpkg")),
        "-q",
    ])
    .ok();
    tingrow(&[
        "triangulate",
        s(&out.join("ground.gpkg")),
        "-o",
        s(&dir.path().join("g.ply")),
        "-q",
    ])
    .ok();
    common::interop(
        "check_contours.py",
        &[
            s(&dir.path().join("c.gpkg")),
            s(&dir.path().join("g.ply")),
            "0.25",
            "0.0005",
        ],
    );
    let laz = sample("lidar_delft_small/small.laz");
    tingrow(&["check", s(&laz), s(&out.join("surface.ply")), "-q"]).ok();
    tingrow(&[
        "check",
        s(&laz),
        s(&out.join("ground.geojson")),
        "--class",
        "2",
        "-q",
    ])
    .ok();
    assert_eq!(png_size(&out.join("surface.png")).0, 1600);
    assert_eq!(png_size(&out.join("dem.png")).0, 1600);
    // The constrained ground TIN with the sample's footprints and roads (data/README.md) as
    // breaklines, drawn beside the plain one, validates with the same breakline files.
    assert!(
        run.stdout
            .contains("exact check: valid constrained Delaunay"),
        "{}",
        run.stdout
    );
    assert_eq!(png_size(&out.join("breaklines.png")).0, 2 * 960 + 24);
    let lines = [
        sample("lidar_delft_small/footprints.geojson"),
        sample("lidar_delft_small/roads.geojson"),
    ];
    let check = tingrow(&[
        "check",
        s(&laz),
        s(&out.join("ground_breaklines.ply")),
        "--class",
        "ground",
        "--breaklines",
        s(&lines[0]),
        s(&lines[1]),
    ])
    .ok();
    assert!(
        check
            .stderr
            .contains("valid constrained Delaunay triangulation"),
        "{}",
        check.stderr
    );
    // Mutation check: the plain ground TIN is no CDT with those breaklines.
    let plain = tingrow(&[
        "check",
        s(&laz),
        s(&out.join("ground.ply")),
        "--class",
        "ground",
        "--breaklines",
        s(&lines[0]),
        s(&lines[1]),
    ]);
    assert_eq!(plain.code, 3, "{}\n{}", plain.stdout, plain.stderr);
    tingrow(&[
        "demo",
        "--out",
        s(&out),
        "--data",
        s(&dir.path().join("missing.laz")),
    ])
    .fails_with("missing.laz: no such file");
}

#[test]
fn generate_and_info_round_trip_every_point_format() {
    let dir = tempfile::tempdir().expect("tempdir");
    let mut reference: Option<serde_json::Value> = None;
    for ext in ["las", "laz", "csv", "ply"] {
        let p = dir.path().join(format!("g.{ext}"));
        tingrow(&["generate", "-o", s(&p), "--n", "2500", "--seed", "9", "-q"]).ok();
        let info = tingrow(&["info", s(&p), "--format", "json", "-q"]).ok();
        let mut v: serde_json::Value = serde_json::from_str(&info.stdout).expect("json");
        assert_eq!(v["points"], 2500);
        for k in [
            "file",
            "files",
            "format",
            "las_version",
            "las_point_format",
            "crs",
        ] {
            v[k] = serde_json::Value::Null;
        }
        match &reference {
            None => reference = Some(v),
            Some(r) => assert_eq!(r, &v, "{ext} reads back differently"),
        }
        let tin = dir.path().join(format!("g-{ext}.ply"));
        tingrow(&["triangulate", s(&p), "-o", s(&tin), "-q"]).ok();
        tingrow(&["check", s(&p), s(&tin), "-q"]).ok();
    }
    let text = tingrow(&["info", s(&sample("lidar_delft_small/small.laz"))]).ok();
    assert!(
        text.stdout.contains("laz (LAS 1.4, point format 8)") && text.stdout.contains("EPSG:7415"),
        "{}",
        text.stdout
    );
}
