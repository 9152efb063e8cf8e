//! The engine against the brute-force oracle of `tingrow_testkit::oracle` on small sets (n ≤ 30): the
//! perturbed-Delaunay triangulation enumerated as every triangle whose perturbed circle holds
//! no other point. The triangle sets must be identical, on general and on heavily degenerate
//! sets (small grids, cocircular sets, collinear runs, duplicates, extreme scales).
//!
//! The oracle itself is checked first: its incircle sign and perturbation cofactors against
//! exact integer determinants (and against a concrete numeric ε), and its output against spade
//! on general-position sets.

use std::collections::{BTreeMap, BTreeSet};

use proptest::prelude::*;
use tingrow::{Algorithm, Duplicates};
use tingrow_gen as gen;
use tingrow_testkit::oracle::{self, CoordTri};
use tingrow_testkit::{props, sets};

/// `det[[x, y, w, 1]]` over four rows, exactly (i128, small integer inputs).
fn det4(rows: [[i128; 4]; 4]) -> i128 {
    fn det3(m: [[i128; 3]; 3]) -> i128 {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    }
    let mut total = 0;
    for col in 0..4 {
        let mut minor = [[0i128; 3]; 3];
        for (r, row) in rows.iter().skip(1).enumerate() {
            let mut k = 0;
            for (c, &v) in row.iter().enumerate() {
                if c != col {
                    minor[r][k] = v;
                    k += 1;
                }
            }
        }
        let sign = if col % 2 == 0 { 1 } else { -1 };
        total += sign * rows[0][col] * det3(minor);
    }
    total
}

fn lifted_rows(p: [[i64; 2]; 4], w: [i128; 4]) -> [[i128; 4]; 4] {
    let mut rows = [[0i128; 4]; 4];
    for k in 0..4 {
        rows[k] = [p[k][0] as i128, p[k][1] as i128, w[k], 1];
    }
    rows
}

fn sign(v: i128) -> i32 {
    v.signum() as i32
}

/// Compares the engine with the oracle on one set (or checks the typed error if the set has
/// no triangulation). Also checks that the oracle's answer is itself a valid triangulation.
fn matches_oracle(points: &[[f64; 2]]) {
    let Some(tri) = props::checked(points, None, Duplicates::First, Algorithm::Growth) else {
        return;
    };
    let want = oracle::brute_force_triangles(points);
    let got = props::coord_triangles(points, &tri.triangles);
    if got != want {
        let missing: Vec<&CoordTri> = want.difference(&got).collect();
        let extra: Vec<&CoordTri> = got.difference(&want).collect();
        panic!("engine differs from the oracle on {points:?}:\n  missing {missing:?}\n  extra {extra:?}");
    }
    // The oracle's own output, as indices, passes the validator (so it is not vacuous).
    let mut index_of: BTreeMap<[u64; 2], u32> = BTreeMap::new();
    for (i, &p) in points.iter().enumerate() {
        index_of.entry(oracle::coord_key(p)).or_insert(i as u32);
    }
    let flat: Vec<u32> = want
        .iter()
        .flat_map(|t| t.iter().map(|k| index_of[k]))
        .collect();
    let report = props::validator_report(points, &flat);
    assert!(
        report.is_valid(),
        "oracle output is not a triangulation: {report}"
    );
}

fn small_int_set(max_coord: i64, max_n: usize) -> impl Strategy<Value = Vec<[f64; 2]>> {
    prop::collection::vec((0..max_coord, 0..max_coord), 3..=max_n)
        .prop_map(|v| v.into_iter().map(|(x, y)| [x as f64, y as f64]).collect())
}

proptest! {
    #![proptest_config(sets::config(1024))]

    /// The oracle's incircle sign is the sign of `det[[x, y, x² + y², 1]]`, its cofactor
    /// signs are those of the determinant with the w column replaced by a unit vector, and
    /// the symbolic rule agrees with a concrete ε: w_p + M^−rank(p) for a large M.
    #[test]
    fn oracle_predicates_match_exact_integer_determinants(c in prop::array::uniform8(-20i64..=20)) {
        let p = [[c[0], c[1]], [c[2], c[3]], [c[4], c[5]], [c[6], c[7]]];
        let f: [[f64; 2]; 4] = p.map(|q| [q[0] as f64, q[1] as f64]);
        let w = p.map(|q| (q[0] * q[0] + q[1] * q[1]) as i128);
        let exact = det4(lifted_rows(p, w));
        prop_assert_eq!(oracle::incircle(f[0], f[1], f[2], f[3]), sign(exact));
        for row in 0..4 {
            let mut unit = [0i128; 4];
            unit[row] = 1;
            prop_assert_eq!(oracle::lift_cofactor(f, row), sign(det4(lifted_rows(p, unit))), "cofactor of row {}", row);
        }
        let distinct = (0..4).all(|i| (i + 1..4).all(|j| p[i] != p[j]));
        if distinct && oracle::orient(f[0], f[1], f[2]) > 0 {
            // Ranks: 0 for the lexicographically largest point. M^(3 − rank) scaled by M^4.
            let mut rank = [0u32; 4];
            for i in 0..4 {
                rank[i] = (0..4).filter(|&j| oracle::lex_greater(f[j], f[i])).count() as u32;
            }
            let m: i128 = 100_000;
            let scaled: [i128; 4] = std::array::from_fn(|k| w[k] * m.pow(4) + m.pow(3 - rank[k]));
            let concrete = det4(lifted_rows(p, scaled));
            prop_assert!(concrete != 0);
            prop_assert_eq!(oracle::perturbed_in_circle(f[0], f[1], f[2], f[3]), concrete > 0);
        }
    }
}

proptest! {
    #![proptest_config(sets::config(256))]

    /// On general-position sets the oracle, spade and the engine agree.
    #[test]
    fn oracle_engine_and_spade_agree_on_general_sets(n in 3usize..=30, seed in any::<u64>(), kind in 0usize..3) {
        let pts = match kind {
            0 => gen::uniform(n, seed),
            1 => gen::clustered_with(n, 2, 1e-3, seed),
            _ => gen::circle(n, seed),
        };
        let want = oracle::brute_force_triangles(&pts);
        prop_assert_eq!(&want, &tingrow_testkit::spade_triangles(&pts), "oracle vs spade");
        matches_oracle(&pts);
    }

    /// Random subsets of small integer grids: ties everywhere, duplicates, collinear runs.
    #[test]
    fn small_integer_sets_match_the_oracle(pts in (2i64..=8).prop_flat_map(|k| small_int_set(k, 30))) {
        matches_oracle(&pts);
    }

    /// Exactly cocircular integer points (with or without centre and inner points).
    #[test]
    fn cocircular_sets_match_the_oracle(r in prop::sample::select(vec![5i64, 25, 65, 85]), cx in -9i64..9, on in 3usize..=26, inner in 0usize..5, seed in any::<u64>()) {
        let mut pts = gen::cocircular_subset(r, [cx, 2], on, inner, seed);
        if seed % 3 == 0 {
            pts.push([cx as f64, 2.0]);
        }
        matches_oracle(&pts);
    }

    /// Collinear runs (exact, integer directions) plus a few points off them.
    #[test]
    fn collinear_runs_match_the_oracle(runs in prop::collection::vec(((-9i64..9, -9i64..9), (-3i64..=3, -3i64..=3), 2usize..9), 1..4), off in prop::collection::vec((-20i64..20, -20i64..20), 0..5)) {
        let mut pts = Vec::new();
        for ((x0, y0), (dx, dy), len) in runs {
            for t in 0..len as i64 {
                pts.push([(x0 + t * dx) as f64, (y0 + t * dy) as f64]);
            }
        }
        pts.extend(off.into_iter().map(|(x, y)| [x as f64, y as f64]));
        pts.truncate(30);
        matches_oracle(&pts);
    }

    /// Nearly degenerate: sevenths and rotated points, rounded.
    #[test]
    fn nearly_degenerate_floats_match_the_oracle(pts in small_int_set(40, 30), rot in 0u32..628) {
        let (s, c) = (rot as f64 / 100.0).sin_cos();
        let pts: Vec<[f64; 2]> = pts.iter().map(|p| [(c * p[0] - s * p[1]) / 7.0, (s * p[0] + c * p[1]) / 7.0]).collect();
        matches_oracle(&pts);
    }

    /// The same degenerate sets near 1e−301, 1e+298 and in the subnormal range.
    #[test]
    fn extreme_scales_match_the_oracle(pts in small_int_set(6, 30), e in prop::sample::select(vec![-1000i32, 990, -1066, -1070])) {
        matches_oracle(&gen::scaled_pow2(&pts, e));
    }
}

/// Every full grid up to 7 × 7 (and the collinear 1 × n ones, which are errors).
#[test]
fn all_small_grids_match_the_oracle() {
    let mut triangulated = 0;
    for nx in 1..=7 {
        for ny in 1..=7 {
            let pts = gen::grid(nx, ny);
            matches_oracle(&pts);
            matches_oracle(&gen::lattice_rotated(nx, ny));
            matches_oracle(&gen::grid_at(nx, ny, [1.0e6 + 0.5, -7.25], 0.125));
            triangulated += (nx > 1 && ny > 1) as usize;
        }
    }
    assert_eq!(triangulated, 36);
}

/// The oracle is not trivially satisfied: on the unit square it keeps exactly one diagonal,
/// the one the documented rule picks. The largest point (1, 1) gets the dominant lift, so it
/// lies outside the circle of the other three: triangle (0, 0), (1, 0), (0, 1) is Delaunay
/// and the diagonal is (1, 0)–(0, 1).
#[test]
fn oracle_picks_the_documented_diagonal_of_a_square() {
    let pts = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
    let tris = oracle::brute_force_triangles(&pts);
    assert_eq!(tris.len(), 2);
    let uses = |p: [f64; 2]| {
        tris.iter()
            .filter(|t| t.contains(&oracle::coord_key(p)))
            .count()
    };
    assert_eq!(
        (
            uses([0.0, 0.0]),
            uses([1.0, 1.0]),
            uses([1.0, 0.0]),
            uses([0.0, 1.0])
        ),
        (1, 1, 2, 2)
    );
    let engine: BTreeSet<CoordTri> =
        props::coord_triangles(&pts, &tingrow::triangulate(&pts).unwrap().triangles);
    assert_eq!(engine, tris);
}
