//! The test kit of tingrow (not published): what the core's integration tests
//! (`crates/tingrow/tests`) and the cargo-fuzz target (`fuzz/`) check triangulations with.
//!
//! * [`oracle`]: an independent perturbed-Delaunay rule and brute-force triangulation (only
//!   `robust` and std), and an exact power-of-two rescaling;
//! * [`props`]: the properties every triangulation a test makes must have, and the typed error
//!   bad input must give;
//! * [`sets`]: the point-set families of the property tests and their proptest strategies
//!   (feature `proptest`, on by default; the fuzz target does without);
//! * [`bytes`] and [`fuzz_case`]: the fuzz input decoder and the check of one fuzz case, which
//!   `make test` also replays over `fuzz/regressions` and `fuzz/corpus-min`;
//! * below: spade's triangles as a reference on general position, and the fixture readers of
//!   the repository's `data/`.

pub mod bytes;
pub mod fuzz_case;
pub mod oracle;
pub mod props;
#[cfg(feature = "proptest")]
pub mod sets;

use std::collections::BTreeSet;
use std::path::PathBuf;

use oracle::{coord_tri, CoordTri};
use spade::{DelaunayTriangulation, Point2, Triangulation as _};

/// Spade's Delaunay triangle set of `points` as coordinate triangles (general position only:
/// spade breaks cocircular ties its own way).
pub fn spade_triangles(points: &[[f64; 2]]) -> BTreeSet<CoordTri> {
    let pts: Vec<Point2<f64>> = points.iter().map(|p| Point2::new(p[0], p[1])).collect();
    let dt: DelaunayTriangulation<Point2<f64>> =
        DelaunayTriangulation::bulk_load(pts).expect("spade bulk load");
    dt.inner_faces()
        .map(|face| {
            let [a, b, c] = face.vertices().map(|v| {
                let p = v.position();
                [p.x, p.y]
            });
            coord_tri(a, b, c)
        })
        .collect()
}

/// True if no interior edge of the triangulation is cocircular (exact incircle strictly
/// negative everywhere): then the Delaunay triangulation is unique and any correct library
/// must produce it.
pub fn strictly_delaunay(points: &[[f64; 2]], tri: &tingrow::Triangulation) -> bool {
    let scaled = oracle::rescaled(points);
    (0..tri.halfedges.len() as u32).all(|e| {
        let f = tri.halfedges[e as usize];
        if f == tingrow::NONE {
            return true;
        }
        let at = |x: u32| scaled[tri.triangles[x as usize] as usize];
        let (u, v, w) = (
            at(e),
            at(tingrow::Triangulation::next_halfedge(e)),
            at(tingrow::Triangulation::prev_halfedge(e)),
        );
        oracle::incircle(u, v, w, at(tingrow::Triangulation::prev_halfedge(f))) < 0
    })
}

/// Path of a file under the repository's `data/` folder.
pub fn data_path(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../data")
        .join(rel)
}

/// A fixture CSV: header `x,y` or `x,y,z`, then one point per line. Panics (fails the test)
/// if the file is missing or malformed: a missing fixture never skips.
pub fn read_csv(rel: &str) -> (Vec<[f64; 2]>, Option<Vec<f64>>) {
    let path = data_path(rel);
    let text = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("fixture {} is missing or unreadable: {e}", path.display()));
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap_or_else(|| panic!("fixture {} is empty", path.display()));
    let columns: Vec<&str> = header.trim().split(',').collect();
    assert!(
        columns == ["x", "y"] || columns == ["x", "y", "z"],
        "fixture {}: unexpected header {header:?}",
        path.display()
    );
    let with_z = columns.len() == 3;
    let mut pts = Vec::new();
    let mut zs = Vec::new();
    for (k, line) in lines.enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let vals: Vec<f64> = line
            .split(',')
            .map(|v| {
                v.trim()
                    .parse::<f64>()
                    .unwrap_or_else(|e| panic!("{}:{}: {e}: {line:?}", path.display(), k + 2))
            })
            .collect();
        assert_eq!(
            vals.len(),
            columns.len(),
            "{}:{}: wrong number of values",
            path.display(),
            k + 2
        );
        pts.push([vals[0], vals[1]]);
        if with_z {
            zs.push(vals[2]);
        }
    }
    (pts, with_z.then_some(zs))
}

/// A Delaunator fixture JSON (`[[x, y], …]`), parsed by hand (numbers only).
pub fn read_json_points(rel: &str) -> Vec<[f64; 2]> {
    let path = data_path(rel);
    let text = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("fixture {} is missing or unreadable: {e}", path.display()));
    let nums: Vec<f64> = text
        .split(|c: char| c == '[' || c == ']' || c == ',' || c.is_whitespace())
        .filter(|s| !s.is_empty())
        .map(|s| {
            s.parse::<f64>()
                .unwrap_or_else(|e| panic!("{}: {e}: {s:?}", path.display()))
        })
        .collect();
    assert!(
        nums.len() % 2 == 0,
        "{}: odd number of values",
        path.display()
    );
    nums.chunks_exact(2).map(|c| [c[0], c[1]]).collect()
}

/// The row of `data/README.md` for `file`: (points, dup, hull, triangles) as the README states
/// them (computed there with exact integer arithmetic, independently of this project's code).
pub fn readme_counts(file: &str) -> (usize, usize, usize, usize) {
    let path = data_path("README.md");
    let text = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("{} is missing: {e}", path.display()));
    let row = text
        .lines()
        .find(|l| l.starts_with("| `") && l.contains(file))
        .unwrap_or_else(|| panic!("data/README.md has no row for {file}"));
    let cells: Vec<&str> = row.split('|').map(str::trim).collect();
    // | file | source | license | points | dup | hull | triangles | bbox | why |
    let num = |s: &str| {
        s.replace(',', "")
            .parse::<usize>()
            .unwrap_or_else(|e| panic!("README cell {s:?}: {e}"))
    };
    (num(cells[4]), num(cells[5]), num(cells[6]), num(cells[7]))
}
