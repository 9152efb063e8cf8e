//! The repository's fixtures (`data/`, provenance in `data/README.md`): each must triangulate
//! validly with the counts the README states (computed there independently, with exact integer
//! arithmetic). A missing or unreadable fixture fails the test; nothing is skipped.

use tingrow::{Algorithm, Duplicates};
use tingrow_testkit::{props, read_csv, read_json_points, readme_counts};

/// Checks one fixture under `algorithms` against its README row; returns the points.
fn fixture(csv: &str, readme_key: &str, algorithms: &[Algorithm]) -> Vec<[f64; 2]> {
    let (pts, _) = read_csv(csv);
    let (points, dup, hull, triangles) = readme_counts(readme_key);
    assert_eq!(
        pts.len(),
        points,
        "{csv}: row count differs from data/README.md"
    );
    for &algorithm in algorithms {
        let tri = props::checked(&pts, None, Duplicates::First, algorithm)
            .unwrap_or_else(|| panic!("{csv}: {algorithm} refused it"));
        assert_eq!(
            tri.num_triangles(),
            triangles,
            "{csv}: {algorithm} triangle count vs README"
        );
        assert_eq!(
            tri.hull.len(),
            hull,
            "{csv}: {algorithm} hull size vs README"
        );
        assert_eq!(
            tri.stats.duplicates, dup,
            "{csv}: {algorithm} duplicates vs README"
        );
    }
    pts
}

const ALL: [Algorithm; 4] = Algorithm::ALL;

#[test]
fn delaunator_ukraine() {
    let pts = fixture(
        "delaunator_fixtures/ukraine.csv",
        "delaunator_fixtures/ukraine.json",
        &ALL,
    );
    assert_eq!(
        read_json_points("delaunator_fixtures/ukraine.json"),
        pts,
        "the CSV is the JSON"
    );
    // Delaunator's second assertion: point 0 moved to (80, 220) gives 1713 triangles.
    let mut moved = pts.clone();
    moved[0] = [80.0, 220.0];
    let tri = props::checked(&moved, None, Duplicates::First, Algorithm::Growth).unwrap();
    assert_eq!(tri.num_triangles(), 1713);
}

#[test]
fn delaunator_robustness1_at_every_scale() {
    let pts = fixture(
        "delaunator_fixtures/robustness1.csv",
        "delaunator_fixtures/robustness1.json",
        &ALL,
    );
    assert_eq!(
        read_json_points("delaunator_fixtures/robustness1.json"),
        pts
    );
    // Scaled as Delaunator does (rounded products): valid, 2V − H − 2 (checked inside).
    for scale in [1e-9, 1e-2, 1e2, 1e9] {
        let scaled: Vec<[f64; 2]> = pts.iter().map(|p| [p[0] * scale, p[1] * scale]).collect();
        for algorithm in ALL {
            props::checked(&scaled, None, Duplicates::First, algorithm)
                .unwrap_or_else(|| panic!("scale {scale}: {algorithm}"));
        }
    }
    // Scaled exactly (powers of two): the very same triangles by index.
    let base = props::checked(&pts, None, Duplicates::First, Algorithm::Growth).unwrap();
    for e in [-1000, -30, 30, 900] {
        let scaled = tingrow_gen::scaled_pow2(&pts, e);
        let tri = props::checked(&scaled, None, Duplicates::First, Algorithm::Growth).unwrap();
        assert_eq!(
            props::index_triangles(&tri.triangles),
            props::index_triangles(&base.triangles),
            "2^{e}"
        );
    }
}

#[test]
fn delaunator_issue13_cocircular() {
    let pts = fixture(
        "delaunator_fixtures/issue13.csv",
        "delaunator_fixtures/issue13.json",
        &ALL,
    );
    assert_eq!(read_json_points("delaunator_fixtures/issue13.json"), pts);
}

#[test]
fn delaunator_issue43_nearly_collinear() {
    let pts = fixture(
        "delaunator_fixtures/issue43.csv",
        "delaunator_fixtures/issue43.json",
        &ALL,
    );
    assert_eq!(read_json_points("delaunator_fixtures/issue43.json"), pts);
}

/// Delaunator's inline cases: the winding of (5,5), (7,5), (7,6) (ours is CCW in y-up, so
/// the triangle is a rotation of [0, 1, 2]; Delaunator's is [0, 2, 1]).
#[test]
fn delaunator_orientation_case_is_counter_clockwise() {
    let pts = [[5.0, 5.0], [7.0, 5.0], [7.0, 6.0]];
    let tri = props::checked(&pts, None, Duplicates::First, Algorithm::Growth).unwrap();
    assert!(props::index_triangles(&tri.triangles) == [[0, 1, 2]].into_iter().collect());
}

#[test]
fn lidar_delft_sample_under_every_policy() {
    let csv = "lidar_delft_small/small_xyz.csv";
    let (pts, z) = read_csv(csv);
    let z = z.expect("the LiDAR CSV has z");
    let (points, dup, hull, triangles) = readme_counts("lidar_delft_small/small.laz");
    assert_eq!(pts.len(), points);
    let groups: Vec<Vec<u32>> = props::location_groups(&pts)
        .into_iter()
        .filter(|g| g.len() > 1)
        .collect();
    assert_eq!(groups.len(), dup, "README: {dup} duplicate");
    let pair = &groups[0];
    let (za, zb) = (z[pair[0] as usize], z[pair[1] as usize]);
    assert_ne!(za, zb, "README: the duplicate has two different z values");
    let (high, low) = if za > zb {
        (pair[0], pair[1])
    } else {
        (pair[1], pair[0])
    };
    for (policy, rep) in [
        (Duplicates::First, pair[0]),
        (Duplicates::Last, pair[1]),
        (Duplicates::Highest, high),
        (Duplicates::Lowest, low),
    ] {
        let tri = props::checked(&pts, Some(&z), policy, Algorithm::Growth).unwrap();
        assert_eq!(
            (tri.num_triangles(), tri.hull.len(), tri.stats.duplicates),
            (triangles, hull, dup),
            "{policy}"
        );
        assert_eq!(tri.vertex_of[pair[0] as usize], rep, "{policy}");
        assert_eq!(tri.vertex_of[pair[1] as usize], rep, "{policy}");
    }
}

/// The LAZ original and its CSV agree: LAS 1.4 header point count, scale, offsets (as the
/// README states) and bounding box (within one quantum: the header stores rounded bounds).
#[test]
fn lidar_laz_header_matches_its_csv() {
    let path = tingrow_testkit::data_path("lidar_delft_small/small.laz");
    let bytes =
        std::fs::read(&path).unwrap_or_else(|e| panic!("{} is missing: {e}", path.display()));
    assert!(bytes.len() > 375, "LAS header too short");
    assert_eq!(&bytes[0..4], b"LASF");
    assert_eq!((bytes[24], bytes[25]), (1, 4), "LAS version");
    let f64_at = |o: usize| f64::from_le_bytes(bytes[o..o + 8].try_into().unwrap());
    let count = u64::from_le_bytes(bytes[247..255].try_into().unwrap());
    let (pts, z) = read_csv("lidar_delft_small/small_xyz.csv");
    assert_eq!(count as usize, pts.len());
    assert_eq!([f64_at(131), f64_at(139), f64_at(147)], [0.001; 3], "scale");
    assert_eq!(
        [f64_at(155), f64_at(163), f64_at(171)],
        [84980.0, 446230.0, 0.0],
        "offsets"
    );
    let z = z.unwrap();
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for (p, &zv) in pts.iter().zip(&z) {
        for (k, v) in [p[0], p[1], zv].into_iter().enumerate() {
            lo[k] = lo[k].min(v);
            hi[k] = hi[k].max(v);
        }
    }
    // Header order: max x, min x, max y, min y, max z, min z.
    let header = [
        f64_at(179),
        f64_at(187),
        f64_at(195),
        f64_at(203),
        f64_at(211),
        f64_at(219),
    ];
    let csv = [hi[0], lo[0], hi[1], lo[1], hi[2], lo[2]];
    for k in 0..6 {
        assert!(
            (header[k] - csv[k]).abs() <= 0.001,
            "bound {k}: header {} vs CSV {}",
            header[k],
            csv[k]
        );
    }
}
