//! The library API: what every writer writes, the matching reader reads back bit for bit;
//! errors have the documented kinds and locations. Every triangulation is validated with
//! `tingrow::check_flat`.

use std::collections::BTreeSet;
use std::path::Path;

use tingrow_io::{
    read_mesh, read_points, read_points_with, write_mesh, write_points, Crs, IoErrorKind, Location,
    MeshFormat, MeshRef, PointCloud, ReadOptions, WritePointsOptions,
};

/// Pseudo-random points with all 53 mantissa bits in use, at projected-coordinate size.
fn cloud(n: usize) -> PointCloud {
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let xy: Vec<[f64; 2]> = (0..n)
        .map(|_| [85_000.0 + 1000.0 * next(), 447_000.0 + 1000.0 * next()])
        .collect();
    let z: Vec<f64> = (0..n).map(|_| -5.0 + 30.0 * next()).collect();
    let mut c = PointCloud::from_xyz(xy, Some(z));
    c.classification = Some((0..n).map(|i| (i % 7) as u8).collect());
    c.intensity = Some((0..n).map(|i| (i * 37 % 65536) as u16).collect());
    c.crs = Some(Crs::from_wkt(
        r#"PROJCS["Amersfoort / RD New",AUTHORITY["EPSG","28992"]]"#,
    ));
    c
}

fn coordinate_triangles(
    xy: &[[f64; 2]],
    z: Option<&[f64]>,
    t: &[u32],
) -> BTreeSet<[(u64, u64, u64); 3]> {
    t.chunks_exact(3)
        .map(|t| {
            let k = |v: u32| {
                let p = xy[v as usize];
                (
                    p[0].to_bits(),
                    p[1].to_bits(),
                    z.map_or(0, |z| z[v as usize].to_bits()),
                )
            };
            let c = [k(t[0]), k(t[1]), k(t[2])];
            let m = (0..3).min_by_key(|&i| c[i]).expect("3");
            [c[m], c[(m + 1) % 3], c[(m + 2) % 3]]
        })
        .collect()
}

#[test]
fn every_mesh_format_reads_back_exactly() {
    let dir = tempfile::tempdir().expect("tempdir");
    let c = cloud(2000);
    let tin = tingrow::triangulate(&c.xy).expect("triangulate");
    assert!(tingrow::check_flat(&c.xy, &tin.triangles).is_valid());
    let mesh = MeshRef {
        xy: &c.xy,
        z: Some(&c.z),
        triangles: &tin.triangles,
        classification: c.classification.as_deref(),
        intensity: c.intensity.as_deref(),
        crs: c.crs.as_ref(),
    };
    let want = coordinate_triangles(&c.xy, Some(&c.z), &tin.triangles);
    for (name, format) in [
        ("t.ply", MeshFormat::Ply),
        ("t.obj", MeshFormat::Obj),
        ("t.off", MeshFormat::Off),
        ("t.geojson", MeshFormat::GeoJson),
        ("t.node", MeshFormat::Triangle),
        ("t.csv", MeshFormat::IndexCsv),
    ] {
        let path = dir.path().join(name);
        let written = write_mesh(&path, None, &mesh).expect("write");
        assert_eq!(written.triangles, tin.num_triangles());
        assert_eq!(MeshFormat::from_path(&path), Some(format));
        let back = read_mesh(&path, None).expect("read");
        if format == MeshFormat::IndexCsv {
            assert!(back.indices_only);
            assert_eq!(back.triangles, tin.triangles);
            continue;
        }
        assert_eq!(back.xy.len(), 2000, "{name}: every point is a vertex");
        let got = coordinate_triangles(&back.xy, back.z.as_deref(), &back.triangles);
        assert!(
            got == want,
            "{name}: {} of {} triangles changed",
            got.symmetric_difference(&want).count() / 2,
            want.len()
        );
        assert!(
            tingrow::check_flat(&back.xy, &back.triangles).is_valid(),
            "{name}"
        );
        if matches!(format, MeshFormat::Ply | MeshFormat::GeoJson) {
            assert_eq!(
                back.crs.as_ref().and_then(|c| c.epsg),
                Some(28992),
                "{name}: CRS"
            );
        }
    }
}

#[test]
fn every_point_format_reads_back() {
    let dir = tempfile::tempdir().expect("tempdir");
    let c = cloud(1500);
    for name in ["p.csv", "p.ply", "p.las", "p.laz"] {
        let path = dir.path().join(name);
        write_points(&path, &c, &WritePointsOptions::default()).expect("write");
        let back = read_points(&path, &ReadOptions::default()).expect("read");
        assert_eq!(back.len(), 1500);
        assert_eq!(back.classification, c.classification, "{name}");
        assert_eq!(back.intensity, c.intensity, "{name}");
        if name.ends_with(".csv") || name.ends_with(".ply") {
            assert_eq!(back.xy, c.xy, "{name}: full precision");
            assert_eq!(back.z, c.z, "{name}");
        } else {
            // LAS stores millimetres.
            for (a, b) in back.xy.iter().zip(&c.xy) {
                assert!(
                    (a[0] - b[0]).abs() <= 0.0005 + 1e-9 && (a[1] - b[1]).abs() <= 0.0005 + 1e-9
                );
            }
            assert_eq!(back.crs.as_ref().and_then(|c| c.epsg), Some(28992));
            assert_eq!(back.source.las_point_format, Some(6));
        }
        let ground = read_points(&path, &ReadOptions::default().classes(vec![2])).expect("read");
        assert_eq!(
            ground.len(),
            c.classification
                .as_ref()
                .expect("classes")
                .iter()
                .filter(|&&k| k == 2)
                .count(),
            "{name}"
        );
        assert!(ground
            .classification
            .as_ref()
            .expect("classes")
            .iter()
            .all(|&k| k == 2));
    }
}

fn err_of(text: &str, name: &str) -> tingrow_io::IoError {
    let dir = tempfile::tempdir().expect("tempdir");
    let p = dir.path().join(name);
    std::fs::write(&p, text).expect("write");
    read_points(&p, &ReadOptions::default()).expect_err("must fail")
}

#[test]
fn text_errors_have_kinds_and_line_numbers() {
    let e = err_of("x,y\n1,2\n3,four\n", "a.csv");
    assert_eq!(
        (e.kind(), e.location()),
        (IoErrorKind::Parse, Some(Location::Line(3)))
    );
    assert_eq!(e.message(), "'four' in column 2 (y) is not a number");
    let e = err_of("# header comment\n1 2 3\n4 5\n", "b.xyz");
    assert_eq!(
        (e.kind(), e.location()),
        (IoErrorKind::Parse, Some(Location::Line(3)))
    );
    let e = err_of("x,y,z\n1,2,3\n4,5,NaN\n", "c.csv");
    assert_eq!(
        (e.kind(), e.location()),
        (IoErrorKind::NonFinite, Some(Location::Line(3)))
    );
    let e = err_of("1,2\n", "d.unknown");
    assert_eq!(e.kind(), IoErrorKind::UnknownFormat);
    assert_eq!(e.kind().name(), "unknown-format");
    let e =
        read_points(Path::new("/no/such/file.csv"), &ReadOptions::default()).expect_err("missing");
    assert_eq!(e.kind(), IoErrorKind::NotFound);
    assert_eq!(e.to_string(), "/no/such/file.csv: no such file");
}

#[test]
fn cancellation_through_the_control() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("big.csv");
    write_points(&path, &cloud(200_000), &WritePointsOptions::default()).expect("write");
    let stop = std::sync::atomic::AtomicBool::new(true);
    let e = read_points_with(&path, &ReadOptions::default(), &stop).expect_err("cancelled");
    assert_eq!(e.kind(), IoErrorKind::Cancelled);
}

#[test]
fn failed_writes_leave_nothing_behind() {
    let dir = tempfile::tempdir().expect("tempdir");
    let c = cloud(10);
    let tin = tingrow::triangulate(&c.xy).expect("triangulate");
    // Index out of range: refused before anything is created.
    let bad = [0u32, 1, 99];
    let mesh = MeshRef {
        xy: &c.xy,
        z: None,
        triangles: &bad,
        classification: None,
        intensity: None,
        crs: None,
    };
    assert!(write_mesh(&dir.path().join("x.ply"), None, &mesh).is_err());
    // Output in a missing folder or under a file.
    let mesh = MeshRef {
        xy: &c.xy,
        z: None,
        triangles: &tin.triangles,
        classification: None,
        intensity: None,
        crs: None,
    };
    let e = write_mesh(&dir.path().join("missing/x.ply"), None, &mesh).expect_err("missing folder");
    assert_eq!(e.kind(), IoErrorKind::OutputPath);
    std::fs::write(dir.path().join("file"), "x").expect("write");
    let e = write_mesh(&dir.path().join("file/x.ply"), None, &mesh).expect_err("under a file");
    assert_eq!(e.kind(), IoErrorKind::OutputPath);
    let names: Vec<_> = std::fs::read_dir(dir.path())
        .expect("dir")
        .map(|e| e.expect("e").file_name())
        .collect();
    assert_eq!(names, vec![std::ffi::OsString::from("file")]);
}

/// LAZ decoded on several threads (LASzip chunks side by side) gives the same points, in the
/// same order, as on one; a class filter and a cut file behave alike too.
#[test]
fn laz_decodes_alike_on_any_number_of_threads() {
    let dir = tempfile::tempdir().expect("tempdir");
    // Several LASzip chunks (50,000 points each) and more than one read batch.
    let c = cloud(330_001);
    let path = dir.path().join("many.laz");
    write_points(&path, &c, &WritePointsOptions::default()).expect("write");
    let one = read_points(&path, &ReadOptions::default()).expect("read");
    assert_eq!(one.len(), c.len());
    for threads in [0, 2, 3] {
        let options = ReadOptions::default().threads(threads);
        let many = read_points(&path, &options).expect("read");
        assert_eq!(many.xy, one.xy, "threads {threads}");
        assert_eq!(many.z, one.z, "threads {threads}");
        assert_eq!(many.classification, one.classification, "threads {threads}");
        assert_eq!(many.intensity, one.intensity, "threads {threads}");
        let ground = read_points(&path, &options.clone().classes(vec![2])).expect("read");
        assert_eq!(ground.len(), c.len() / 7 + usize::from(c.len() % 7 > 2));
    }
    // A file cut in the middle of its points is refused on many threads as on one.
    let bytes = std::fs::read(&path).expect("read file");
    let cut = dir.path().join("cut.laz");
    std::fs::write(&cut, &bytes[..bytes.len() * 2 / 3]).expect("write cut");
    let e1 = read_points(&cut, &ReadOptions::default()).expect_err("cut file");
    let e2 = read_points(&cut, &ReadOptions::default().threads(2)).expect_err("cut file");
    assert_eq!(e1.kind(), e2.kind(), "{e1} / {e2}");
}
