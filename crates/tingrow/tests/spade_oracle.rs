mod common;
use common::*;
use tingrow::Algorithm;

#[test]
fn growth_matches_spade_on_uniform_points() {
    for (n, seed) in [(10, 1), (100, 2), (1000, 3), (20000, 4)] {
        let pts = uniform(n, seed);
        let tri = valid(&pts, Algorithm::Growth);
        assert_eq!(
            coord_triangles(&pts, &tri.triangles),
            spade_triangles(&pts),
            "n = {n}"
        );
    }
}

#[test]
fn paper_algorithms_match_spade() {
    for (n, seed) in [(10, 5), (200, 6), (700, 7)] {
        let pts = uniform(n, seed);
        let expect = spade_triangles(&pts);
        for algorithm in [Algorithm::PaperA, Algorithm::PaperB, Algorithm::PaperC] {
            let tri = valid(&pts, algorithm);
            assert_eq!(
                coord_triangles(&pts, &tri.triangles),
                expect,
                "{algorithm} n = {n}"
            );
        }
    }
}
