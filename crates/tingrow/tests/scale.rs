//! Scale invariance: multiplying every coordinate by a power of two is exact and changes no
//! predicate sign, so the triangulation by index must be identical — at any exponent the
//! doubles allow, down to subnormal coordinates and up to ~1e+308.

use proptest::prelude::*;
use tingrow::{Algorithm, Duplicates};
use tingrow_testkit::{oracle, props, sets};

const NORMAL_RANGE: &[sets::Kind] = &[
    sets::Kind::Uniform,
    sets::Kind::Clustered,
    sets::Kind::Multiscale,
    sets::Kind::NearCircle,
    sets::Kind::Grid,
    sets::Kind::RotatedGrid,
    sets::Kind::LatticeRotated,
    sets::Kind::IntegerCircle,
    sets::Kind::CollinearRuns,
    sets::Kind::NearCollinear,
    sets::Kind::DuplicateGrid,
    sets::Kind::LidarTile,
    sets::Kind::DenseMmTile,
];

proptest! {
    #![proptest_config(sets::config(256))]

    #[test]
    fn power_of_two_scaling_keeps_the_triangulation((kind, n, seed) in sets::any_set(NORMAL_RANGE, 2000), t in 0.0f64..=1.0) {
        let pts = sets::make(kind, n, seed);
        let (top, bottom) = oracle::bit_range(&pts).unwrap();
        // Exponents that keep every bit: bottom + e ≥ −1074 and top + e ≤ 1023.
        let (lo, hi) = (-1074 - bottom, 1023 - top);
        let e = lo + ((hi - lo) as f64 * t).round() as i32;
        let scaled = tingrow_gen::scaled_pow2(&pts, e);
        let back = tingrow_gen::scaled_pow2(&scaled, -e);
        prop_assert!(back == pts, "scaling by 2^{} must be exact", e);
        let a = props::checked(&pts, None, Duplicates::First, Algorithm::Growth).expect("triangulable");
        let b = props::checked(&scaled, None, Duplicates::First, Algorithm::Growth).expect("triangulable");
        prop_assert!(props::index_triangles(&a.triangles) == props::index_triangles(&b.triangles), "2^{}: triangles differ", e);
        prop_assert_eq!(a.hull.len(), b.hull.len());
        prop_assert_eq!(&a.vertex_of, &b.vertex_of);
    }
}
