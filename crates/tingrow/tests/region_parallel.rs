//! Growth over a subset (region finality) and the multi-core engine built on it.
//!
//! * Region growth: the final triangles of any region are triangles of the full
//!   triangulation; tiles of a set, each with a halo, give a union of owned final triangles
//!   that is a subset of the full result; growth from a known Delaunay edge gives the same
//!   triangulation as growth from the hull; a bad seed is a typed error.
//! * Multi-core: the same triangle set as one thread for every thread count and tile size, on
//!   every point-set family — with more threads than cores, with tiles so small that most
//!   triangles are left to the final pass, and with clustered data that leaves tiles empty.

use proptest::prelude::*;
use std::collections::BTreeSet;
use tingrow::region::{is_final, triangulate_region, Rect, Seed};
use tingrow::{Error, Triangulation};
use tingrow_gen as gen;
use tingrow_testkit::oracle::CoordTri;
use tingrow_testkit::props;
use tingrow_testkit::sets::{self, Kind};

fn full_set(points: &[[f64; 2]]) -> BTreeSet<CoordTri> {
    let tri = tingrow::triangulate(points).expect("full triangulation");
    props::coord_triangles(points, &tri.triangles)
}

/// Splits the domain into `k × k` tiles, loads each with a halo, and returns the final
/// triangles owned by each tile (lexicographically smallest vertex inside, half-open bounds).
fn tile_finals(points: &[[f64; 2]], k: usize, halo: f64) -> (Vec<BTreeSet<CoordTri>>, usize) {
    let domain = Rect::bounding(points).unwrap();
    let (w, h) = (domain.max[0] - domain.min[0], domain.max[1] - domain.min[1]);
    let edge = |lo: f64, len: f64, i: usize| {
        if i == k {
            f64::INFINITY
        } else {
            lo + len * i as f64 / k as f64
        }
    };
    let mut out = Vec::new();
    let mut made = 0;
    for j in 0..k {
        for i in 0..k {
            let own = [
                edge(domain.min[0], w, i),
                edge(domain.min[1], h, j),
                edge(domain.min[0], w, i + 1),
                edge(domain.min[1], h, j + 1),
            ];
            let own_lo = [
                if i == 0 { f64::NEG_INFINITY } else { own[0] },
                if j == 0 { f64::NEG_INFINITY } else { own[1] },
            ];
            let region = Rect::new(
                [
                    (own[0] - halo).max(domain.min[0]),
                    (own[1] - halo).max(domain.min[1]),
                ],
                [
                    (own[2] + halo).min(domain.max[0]),
                    (own[3] + halo).min(domain.max[1]),
                ],
            );
            let loaded: Vec<[f64; 2]> = points
                .iter()
                .copied()
                .filter(|&p| region.contains(p))
                .collect();
            let mut finals = BTreeSet::new();
            if let Ok(part) = triangulate_region(&loaded, &region, &domain, Seed::Hull) {
                made += part.triangulation.num_triangles();
                for t in part.final_triangles() {
                    let v = t.map(|i| loaded[i as usize]);
                    let low = v.iter().copied().fold(v[0], |m, p| {
                        if (p[0], p[1]) < (m[0], m[1]) {
                            p
                        } else {
                            m
                        }
                    });
                    let inside = low[0] >= own_lo[0]
                        && low[0] < own[2]
                        && low[1] >= own_lo[1]
                        && low[1] < own[3];
                    if inside {
                        finals.insert(tingrow_testkit::oracle::coord_tri(v[0], v[1], v[2]));
                    }
                }
            }
            out.push(finals);
        }
    }
    (out, made)
}

#[test]
fn tile_final_triangles_are_a_disjoint_subset_of_the_full_result() {
    let families = [
        Kind::Uniform,
        Kind::Clustered,
        Kind::Grid,
        Kind::RotatedGrid,
        Kind::LidarTile,
        Kind::IntegerCircle,
        Kind::CollinearRuns,
        Kind::Duplicates,
    ];
    for kind in families {
        let points = sets::make(kind, 3000, 7);
        let full = full_set(&points);
        let domain = Rect::bounding(&points).unwrap();
        let spacing = ((domain.max[0] - domain.min[0]) * (domain.max[1] - domain.min[1])
            / points.len() as f64)
            .sqrt();
        let (tiles, _) = tile_finals(&points, 3, 6.0 * spacing);
        let mut union = BTreeSet::new();
        let mut total = 0;
        for t in &tiles {
            assert!(
                t.is_subset(&full),
                "{kind:?}: a final triangle is not in the full triangulation"
            );
            total += t.len();
            union.extend(t.iter().copied());
        }
        assert_eq!(
            union.len(),
            total,
            "{kind:?}: two tiles own the same triangle"
        );
        if matches!(kind, Kind::Uniform | Kind::Grid | Kind::LidarTile) {
            assert!(
                total * 10 > full.len() * 8,
                "{kind:?}: only {total} of {} triangles final",
                full.len()
            );
        }
    }
}

#[test]
fn a_region_holding_everything_is_entirely_final() {
    let points = gen::uniform(2000, 3);
    let domain = Rect::bounding(&points).unwrap();
    let part = triangulate_region(&points, &domain, &domain, Seed::Hull).unwrap();
    assert_eq!(part.final_count(), part.triangulation.num_triangles());
    assert!(tingrow::check_flat(&points, &part.triangulation.triangles).is_valid());
}

#[test]
fn a_triangle_whose_circle_leaves_the_region_is_not_final() {
    let domain = Rect::new([0.0, 0.0], [10.0, 10.0]);
    let loaded = Rect::new([0.0, 0.0], [5.0, 10.0]);
    // Circumcircle centred (4.5, 5) with radius about 1.8: crosses x = 5.
    assert!(!is_final(
        [3.0, 4.0],
        [6.0, 4.0],
        [4.5, 7.0],
        &loaded,
        &domain
    ));
    assert!(is_final(
        [1.0, 1.0],
        [2.0, 1.0],
        [1.5, 2.0],
        &loaded,
        &domain
    ));
    // Clipping to the domain: a circle bulging outside the domain on the left is still final.
    // (Centre (-4.85, 5), radius 5.05: outside the domain except a sliver x in [0, 0.2].)
    assert!(is_final(
        [0.1, 4.0],
        [0.2, 5.0],
        [0.1, 6.0],
        &loaded,
        &domain
    ));
}

#[test]
fn growth_from_a_known_delaunay_edge_gives_the_same_triangulation() {
    for kind in [
        Kind::Uniform,
        Kind::Grid,
        Kind::CocircularRings,
        Kind::Duplicates,
    ] {
        let points = sets::make(kind, 800, 11);
        let tri = tingrow::triangulate(&points).unwrap();
        let domain = Rect::bounding(&points).unwrap();
        // Seed with an interior edge and with a hull edge.
        let interior = (0..tri.halfedges.len())
            .find(|&e| tri.halfedges[e] != tingrow::NONE)
            .unwrap();
        let hull_edge = (0..tri.halfedges.len())
            .find(|&e| tri.halfedges[e] == tingrow::NONE)
            .unwrap();
        for e in [interior, hull_edge] {
            let (a, b) = (
                tri.triangles[e],
                tri.triangles[Triangulation::next_halfedge(e as u32) as usize],
            );
            let part = triangulate_region(&points, &domain, &domain, Seed::Edge(a, b)).unwrap();
            assert_eq!(
                props::coord_triangles(&points, &part.triangulation.triangles),
                props::coord_triangles(&points, &tri.triangles),
                "{kind:?} seeded at {a}-{b}"
            );
            assert!(tingrow::check_flat(&points, &part.triangulation.triangles).is_valid());
        }
    }
}

#[test]
fn a_seed_that_is_not_a_delaunay_edge_is_a_typed_error() {
    let points = gen::grid(5, 5);
    let domain = Rect::bounding(&points).unwrap();
    // Opposite corners of the grid: far from any Delaunay edge.
    let err = triangulate_region(&points, &domain, &domain, Seed::Edge(0, 24)).unwrap_err();
    assert_eq!(err, Error::InvalidSeed { a: 0, b: 24 });
    assert_eq!(err.kind(), "invalid-seed");
    // Collinear hull points two apart: one side empty, but not an edge.
    let err = triangulate_region(&points, &domain, &domain, Seed::Edge(0, 2)).unwrap_err();
    assert_eq!(err.kind(), "invalid-seed");
    let err = triangulate_region(&points, &domain, &domain, Seed::Edge(0, 99)).unwrap_err();
    assert_eq!(err.kind(), "invalid-seed");
}

/// Issue 13's weakness in the seed check of region growth (`Engine::is_delaunay_edge`): a
/// seed whose open segment passes through another point, with points on both sides, passed the
/// incircle test of its best left and right points (the point on the segment is on neither
/// side), and growth from that non-edge went on. Here (1, 0) lies on the seed (0, 0) — (4, 0);
/// (2, ±10) are far enough that the circle through the seed and (2, 10) misses (2, −10).
/// Also at scales that make float distances tie (the seed from (12, −12) to (0, 0) passes
/// through (2.8e−40, −2.8e−40)). The growth went on from the non-edge and stopped short
/// (`Internal { TooFewTriangles }`, before the self-checks `TriangleLimit`); the pipeline now
/// refuses such a seed with an exact scan for a point on the segment
/// (`predicates::on_open_segment`). `Engine::is_delaunay_edge` alone still misses the case.
#[test]
fn a_seed_through_a_point_on_its_segment_is_a_typed_error() {
    let points = [
        [0.0, 0.0],
        [4.0, 0.0],
        [1.0, 0.0],
        [2.0, 10.0],
        [2.0, -10.0],
    ];
    let domain = Rect::bounding(&points).unwrap();
    let err = triangulate_region(&points, &domain, &domain, Seed::Edge(0, 1)).unwrap_err();
    assert_eq!(err, Error::InvalidSeed { a: 0, b: 1 });
    let t = 2.7550648847397363e-40;
    let points = [
        [12.0, -12.0],
        [0.0, 0.0],
        [t, -t],
        [0.0, 1.0],
        [-11.0, 0.0],
        [1.0, -20.0],
    ];
    let domain = Rect::bounding(&points).unwrap();
    let err = triangulate_region(&points, &domain, &domain, Seed::Edge(0, 1)).unwrap_err();
    assert_eq!(err, Error::InvalidSeed { a: 0, b: 1 });
    // The real edges of that set still seed the same triangulation.
    let tri = tingrow::triangulate(&points).unwrap();
    for e in 0..tri.triangles.len() {
        let (a, b) = (
            tri.triangles[e],
            tri.triangles[Triangulation::next_halfedge(e as u32) as usize],
        );
        let part = triangulate_region(&points, &domain, &domain, Seed::Edge(a, b)).unwrap();
        assert_eq!(
            props::index_triangles(&part.triangulation.triangles),
            props::index_triangles(&tri.triangles),
            "seeded at {a}-{b}"
        );
    }
}

/// Multi-core run, fully checked, compared with one thread.
fn assert_parallel_same(
    points: &[[f64; 2]],
    threads: usize,
    tiles_per_thread: usize,
    label: &str,
) -> tingrow::ParallelStats {
    assert_parallel_same_halo(points, threads, tiles_per_thread, 6.0, label)
}

fn assert_parallel_same_halo(
    points: &[[f64; 2]],
    threads: usize,
    tiles_per_thread: usize,
    halo: f64,
    label: &str,
) -> tingrow::ParallelStats {
    let single = tingrow::triangulate(points).unwrap();
    let par = Triangulation::builder()
        .threads(threads)
        .tiles_per_thread(tiles_per_thread)
        .halo(halo)
        .build(points)
        .unwrap();
    props::assert_triangulation(points, None, tingrow::Duplicates::First, &par);
    assert_eq!(
        props::index_triangles(&par.triangles),
        props::index_triangles(&single.triangles),
        "{label}: threads {threads} tiles/thread {tiles_per_thread}"
    );
    let Some(split) = par.stats.parallel else {
        // Points in strictly convex position go to the convex engine on any thread count: no
        // split, no search.
        assert_eq!(
            par.num_triangles() + 2,
            par.stats.vertices,
            "{label}: all on the hull"
        );
        assert_eq!(par.stats.points_evaluated, 0, "{label}");
        return tingrow::ParallelStats::default();
    };
    assert_eq!(
        split.tile_triangles + split.final_pass_triangles,
        par.num_triangles(),
        "{label}"
    );
    split
}

#[test]
fn multi_core_equals_one_thread_on_every_family() {
    for &kind in sets::ALL {
        let points = sets::make(kind, 4000, 5);
        if props::expected_error(&points, None, tingrow::Duplicates::First).is_some() {
            continue;
        }
        for (threads, tiles) in [(2, 4), (3, 1), (8, 2)] {
            assert_parallel_same(&points, threads, tiles, &format!("{kind:?}"));
        }
    }
}

#[test]
fn tiny_tiles_leave_most_triangles_to_the_final_pass() {
    let points = gen::uniform(3000, 9);
    let split = assert_parallel_same_halo(&points, 16, 64, 0.0, "uniform, tiny tiles, no halo");
    assert!(split.tiles >= 40, "{split:?}");
    assert!(
        split.final_pass_triangles > split.tile_triangles,
        "{split:?}"
    );
}

#[test]
fn clustered_data_with_empty_tiles() {
    // Three tight clusters in a large empty square: most tiles load nothing.
    let mut points = gen::clustered_with(3000, 3, 1e-4, 21);
    points.push([0.0, 0.0]);
    points.push([1.0, 1.0]);
    points.push([1.0, 0.0]);
    let split = assert_parallel_same(&points, 8, 8, "sparse clusters");
    assert!(split.tiles >= 32);
}

#[test]
fn all_cores_is_the_default_for_threads_zero() {
    let small = gen::uniform(5000, 2);
    let one = Triangulation::builder().threads(0).build(&small).unwrap();
    assert!(
        one.stats.parallel.is_none(),
        "small inputs stay on one thread"
    );
    let points = gen::uniform(tingrow::PARALLEL_MIN_POINTS, 2);
    let par = Triangulation::builder().threads(0).build(&points).unwrap();
    let split = par.stats.parallel.unwrap();
    assert_eq!(
        split.threads,
        std::thread::available_parallelism().map_or(1, |n| n.get())
    );
    assert!(tingrow::check_flat(&points, &par.triangles).is_valid());
}

proptest! {
    #![proptest_config(sets::config(256))]

    #[test]
    fn multi_core_equals_one_thread_on_random_sets(
        (kind, n, seed) in sets::any_set(sets::ALL, 1500),
        threads in 2usize..9,
        tiles in 1usize..12,
        halo in prop_oneof![Just(6.0), 0.0f64..8.0],
    ) {
        let points = sets::make(kind, n, seed);
        prop_assume!(props::expected_error(&points, None, tingrow::Duplicates::First).is_none());
        assert_parallel_same_halo(&points, threads, tiles, halo, &format!("{kind:?} n={n} seed={seed}"));
    }
}
