//! Round trips through independent readers: what `tingrow` writes, laspy (LAS/LAZ), plyfile
//! and trimesh (PLY, OBJ, OFF), json + shapely (GeoJSON) and Triangle's own loader (.node/.ele)
//! read back unchanged. The checker scripts are in tests/interop/; they run with the project's
//! `.venv` Python, which is created by scripts/venv.sh when missing (never skipped).

mod common;

use common::{interop, s, sample, tingrow};

#[test]
fn las_and_laz_are_read_by_laspy() {
    let dir = tempfile::tempdir().expect("tempdir");
    let csv = dir.path().join("pts.csv");
    tingrow(&[
        "generate",
        "-o",
        s(&csv),
        "--n",
        "3000",
        "--seed",
        "5",
        "-q",
    ])
    .ok();
    for ext in ["las", "laz"] {
        let p = dir.path().join(format!("pts.{ext}"));
        tingrow(&["generate", "-o", s(&p), "--n", "3000", "--seed", "5", "-q"]).ok();
        interop("check_las.py", &[s(&p), s(&csv), "3000"]);
        // And our own reader reads back what laspy read.
        let info = tingrow(&["info", s(&p), "--format", "json"]).ok();
        let v: serde_json::Value = serde_json::from_str(&info.stdout).expect("json");
        assert_eq!(v["points"], 3000);
        assert_eq!(v["crs"]["epsg"], 28992);
    }
}

#[test]
fn ply_from_real_lidar_is_read_by_plyfile_and_trimesh() {
    let dir = tempfile::tempdir().expect("tempdir");
    let ply = dir.path().join("tin.ply");
    tingrow(&[
        "triangulate",
        s(&sample("lidar_delft_small/small.laz")),
        "-o",
        s(&ply),
        "-q",
    ])
    .ok();
    // 39,233 points with one duplicate: 39,232 vertices and 2·39232 − 32 − 2 triangles.
    interop("check_ply.py", &[s(&ply), "39232", "78430", "las"]);
}

#[test]
fn obj_and_off_are_read_by_trimesh() {
    let dir = tempfile::tempdir().expect("tempdir");
    let laz = sample("lidar_delft_small/small.laz");
    for ext in ["ply", "obj", "off"] {
        tingrow(&[
            "triangulate",
            s(&laz),
            "--class",
            "2",
            "-o",
            s(&dir.path().join(format!("g.{ext}"))),
            "-q",
        ])
        .ok();
    }
    let p = |n: &str| dir.path().join(n);
    interop(
        "check_obj_off.py",
        &[s(&p("g.obj")), s(&p("g.off")), s(&p("g.ply")), "prj"],
    );
}

#[test]
fn geojson_is_valid_ccw_polygons_for_shapely() {
    let dir = tempfile::tempdir().expect("tempdir");
    let gj = dir.path().join("ukraine.geojson");
    let csv = sample("delaunator_fixtures/ukraine.csv");
    tingrow(&["triangulate", s(&csv), "-o", s(&gj), "-q"]).ok();
    interop("check_geojson.py", &[s(&gj), "1711", s(&csv)]);
    // Real LiDAR ground points: the CRS member, and coordinates at 4.5e5 kept to the last bit
    // (compared with laspy's reading of the same LAZ file).
    let laz = sample("lidar_delft_small/small.laz");
    let gj = dir.path().join("delft.geojson");
    let stats = tingrow(&[
        "triangulate",
        s(&laz),
        "--class",
        "2",
        "-o",
        s(&gj),
        "--stats",
        "json",
        "-q",
    ])
    .ok();
    let v: serde_json::Value = serde_json::from_str(&stats.stdout).expect("json");
    let nt = v["triangles"].as_u64().expect("count").to_string();
    interop("check_geojson.py", &[s(&gj), &nt, s(&laz), "2", "7415"]);
}

#[test]
fn node_ele_is_read_by_triangle() {
    let dir = tempfile::tempdir().expect("tempdir");
    let csv = sample("delaunator_fixtures/ukraine.csv");
    tingrow(&[
        "triangulate",
        s(&csv),
        "-o",
        s(&dir.path().join("uk.node")),
        "-q",
    ])
    .ok();
    tingrow(&[
        "triangulate",
        s(&csv),
        "-o",
        s(&dir.path().join("uk.ply")),
        "-q",
    ])
    .ok();
    assert!(dir.path().join("uk.ele").is_file());
    interop(
        "check_triangle.py",
        &[s(dir.path()), "uk", s(&dir.path().join("uk.ply"))],
    );
}

#[test]
fn las_versions_and_point_formats_0_to_10_written_by_laspy_are_read() {
    let dir = tempfile::tempdir().expect("tempdir");
    interop("write_las_formats.py", &[s(dir.path())]);
    let mut seen = 0;
    for (version, formats) in [("1.2", 0..=3), ("1.3", 4..=5), ("1.4", 6..=10)] {
        for pf in formats {
            for ext in ["las", "laz"] {
                let p = dir.path().join(format!("v{version}_pf{pf}.{ext}"));
                let info = tingrow(&["info", s(&p), "--format", "json", "-q"]).ok();
                let v: serde_json::Value = serde_json::from_str(&info.stdout).expect("json");
                assert_eq!(v["points"], 100, "{}", p.display());
                assert_eq!(v["las_version"], version);
                assert_eq!(v["las_point_format"], pf);
                assert_eq!(
                    v["bbox"],
                    serde_json::json!([1000.0, 2000.0, 1009.0, 2009.0])
                );
                assert_eq!(v["z_range"], serde_json::json!([0.0, 8.1]));
                assert_eq!(v["classes"], serde_json::json!({"2": 50, "6": 50}));
                // The class filter and a triangulation of the 10 x 10 grid (cocircular everywhere).
                let out = dir.path().join(format!("v{version}_pf{pf}_{ext}.ply"));
                tingrow(&["triangulate", s(&p), "--class", "2", "-o", s(&out), "-q"]).ok();
                tingrow(&["check", s(&p), s(&out), "--class", "2", "-q"]).ok();
                let mesh = tingrow_io::read_mesh(&out, None).expect("read");
                assert_eq!(
                    mesh.num_triangles(),
                    2 * 4 * 9,
                    "a 5 x 10 grid has 72 triangles"
                );
                seen += 1;
            }
        }
    }
    assert_eq!(seen, 22);
}
