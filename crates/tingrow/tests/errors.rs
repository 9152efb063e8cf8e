//! Bad input gets the right typed error (`tingrow::Error`), never a panic: non-finite values
//! (named by index), fewer than three distinct points, all collinear, a coordinate spread
//! past the supported limit, missing or mismatched z, cancellation. Each error's `kind()` is
//! its documented name and its message is one line.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use proptest::prelude::*;
use tingrow::{
    Algorithm, Control, Duplicates, Error, PointSet, Triangulation, MAX_POINTS, MAX_SPREAD_BITS,
};
use tingrow_gen as gen;
use tingrow_testkit::{props, sets};

fn err(points: &[[f64; 2]]) -> Error {
    tingrow::triangulate(points).expect_err("must be refused")
}

fn assert_kind(e: &Error, kind: &str) {
    assert_eq!(e.kind(), kind, "{e:?}");
    let msg = e.to_string();
    assert!(
        !msg.is_empty() && !msg.contains('\n'),
        "one-line message: {msg:?}"
    );
}

proptest! {
    #![proptest_config(sets::config(256))]

    /// NaN or ±infinity anywhere: `NonFinite` naming the first bad point, for every algorithm.
    #[test]
    fn non_finite_coordinates_name_the_first_bad_point(n in 3usize..500, at in any::<prop::sample::Index>(), later in any::<prop::sample::Index>(), v in prop::sample::select(vec![f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -f64::NAN]), axis in 0usize..2, a in 0usize..4) {
        let mut pts = gen::uniform(n, n as u64);
        let i = at.index(n);
        pts[i][axis] = v;
        let j = i + later.index(n - i);
        pts[j][1 - axis] = f64::NAN;
        let e = Triangulation::builder().algorithm(Algorithm::ALL[a]).build(&pts).unwrap_err();
        prop_assert_eq!(&e, &Error::NonFinite { index: i });
        assert_kind(&e, "non-finite");
    }

    /// A non-finite z is named by index too.
    #[test]
    fn non_finite_z_names_the_point(n in 3usize..300, at in any::<prop::sample::Index>(), p in 0usize..4) {
        let pts = gen::uniform(n, 1);
        let mut z = gen::z_levels(n, 5, 2);
        let i = at.index(n);
        z[i] = f64::NAN;
        let e = Triangulation::builder().duplicates(Duplicates::ALL[p]).build_with_z(&pts, &z).unwrap_err();
        prop_assert_eq!(&e, &Error::NonFinite { index: i });
    }

    /// Exactly collinear sets of any size, direction, scale and duplication: `AllCollinear`
    /// with the distinct count.
    #[test]
    fn all_collinear_sets_are_refused(origin in (-1000i64..1000, -1000i64..1000), dir in (-50i64..50, -50i64..50), ts in prop::collection::vec(-300i64..300, 3..400), e in prop::sample::select(vec![0i32, -1000, 990, -1066]), a in 0usize..4) {
        prop_assume!(dir != (0, 0));
        let line: Vec<[f64; 2]> = ts.iter().map(|&t| [(origin.0 + t * dir.0) as f64, (origin.1 + t * dir.1) as f64]).collect();
        let pts = gen::scaled_pow2(&line, e);
        let mut distinct: Vec<i64> = ts.clone();
        distinct.sort_unstable();
        distinct.dedup();
        let got = Triangulation::builder().algorithm(Algorithm::ALL[a]).build(&pts);
        let want = if distinct.len() < 3 { Error::TooFewPoints { distinct: distinct.len() } } else { Error::AllCollinear { distinct: distinct.len() } };
        prop_assert_eq!(got.unwrap_err(), want);
    }

    /// Fewer than three distinct points, however many copies.
    #[test]
    fn fewer_than_three_distinct_points_are_refused(copies in prop::collection::vec(0usize..2, 0..50), a in 0usize..4) {
        let two = [[1.5, -2.0], [0.0, 3.0]];
        let pts: Vec<[f64; 2]> = copies.iter().map(|&k| two[k]).collect();
        let distinct = copies.iter().collect::<std::collections::BTreeSet<_>>().len();
        let e = Triangulation::builder().algorithm(Algorithm::ALL[a]).build(&pts).unwrap_err();
        prop_assert_eq!(&e, &Error::TooFewPoints { distinct });
        assert_kind(&e, "too-few-points");
    }

    /// Spread: accepted up to `MAX_SPREAD_BITS` between highest and lowest set bit (and then
    /// triangulated validly), refused past it — on both sides of the limit, at any magnitude.
    #[test]
    fn coordinate_spread_limit_is_exact(top in -900i32..900, extra in 0u32..=2, n in 3usize..200, seed in any::<u64>()) {
        let spread = MAX_SPREAD_BITS - 1 + extra; // 299, 300, 301
        let bottom = top - spread as i32;
        prop_assume!(bottom >= -1074 && top <= 1023);
        let mut pts = gen::scaled_pow2(&gen::grid(3, 3), top - 2); // grid values up to 2 → top bit `top − 1`
        let pow2 = |e: i32| gen::scaled_pow2(&[[1.0, 0.0]], e)[0][0];
        pts.push([pow2(top), 0.0]);
        pts.push([0.0, pow2(bottom)]);
        pts.extend(gen::scaled_pow2(&gen::uniform(n, seed), top - 1).iter().map(|p| [p[0], p[1]]));
        let got = tingrow::triangulate(&pts);
        if spread > MAX_SPREAD_BITS {
            let e = got.unwrap_err();
            prop_assert!(matches!(e, Error::CoordinateSpread { bits, max } if max == MAX_SPREAD_BITS && bits > max), "{:?}", e);
            assert_kind(&e, "coordinate-spread");
        } else {
            prop_assert!(got.is_ok(), "spread {} must be accepted: {:?}", spread, got.err());
            props::checked(&pts, None, Duplicates::First, Algorithm::Growth).unwrap();
        }
    }
}

#[test]
fn empty_single_and_two_points_are_too_few() {
    assert_eq!(err(&[]), Error::TooFewPoints { distinct: 0 });
    assert_eq!(err(&[[1.0, 2.0]]), Error::TooFewPoints { distinct: 1 });
    assert_eq!(
        err(&[[1.0, 2.0], [3.0, 4.0]]),
        Error::TooFewPoints { distinct: 2 }
    );
    assert_eq!(
        err(&[[1.0, 2.0], [1.0, 2.0], [1.0, 2.0]]),
        Error::TooFewPoints { distinct: 1 }
    );
}

/// Delaunator's all-collinear case (0,0), (1,0), (3,0), (2,0).
#[test]
fn delaunator_collinear_case_is_refused() {
    let e = err(&[[0.0, 0.0], [1.0, 0.0], [3.0, 0.0], [2.0, 0.0]]);
    assert_eq!(e, Error::AllCollinear { distinct: 4 });
    assert_kind(&e, "all-collinear");
}

#[test]
fn spread_far_past_the_limit_is_refused() {
    let e = err(&[[1.0, 0.0], [0.0, 1e-300], [1.0, 1.0]]);
    assert!(
        matches!(
            e,
            Error::CoordinateSpread {
                max: MAX_SPREAD_BITS,
                ..
            }
        ),
        "{e:?}"
    );
    let e = err(&[[1e300, 0.0], [0.0, 1.0], [1.0, 1.0]]);
    assert_kind(&e, "coordinate-spread");
}

#[test]
fn z_policies_need_z_of_the_right_length() {
    let pts = gen::uniform(10, 3);
    for policy in [Duplicates::Highest, Duplicates::Lowest] {
        let e = Triangulation::builder()
            .duplicates(policy)
            .build(&pts)
            .unwrap_err();
        assert_eq!(e, Error::MissingZ);
        assert_kind(&e, "missing-z");
    }
    let e = Triangulation::builder()
        .build_with_z(&pts, &[1.0; 9])
        .unwrap_err();
    assert_eq!(e, Error::LengthMismatch { points: 10, z: 9 });
    assert_kind(&e, "length-mismatch");
    // First and Last do not need z.
    assert!(Triangulation::builder()
        .duplicates(Duplicates::Last)
        .build(&pts)
        .is_ok());
}

/// More points than half-edge ids can address is refused before any point is read.
#[test]
fn too_many_points_is_refused_up_front() {
    let n = u32::MAX as usize;
    let e = PointSet::from_fn(n, |_| panic!("no point may be read")).unwrap_err();
    assert_eq!(
        e,
        Error::TooManyPoints {
            count: n,
            max: MAX_POINTS
        }
    );
    assert_kind(&e, "too-many-points");
}

struct Counting {
    calls: AtomicU64,
    last_done: AtomicU64,
    stop_after: u64,
}

impl Control for Counting {
    fn keep_going(&self, done: u64, total: u64) -> bool {
        assert!(done <= total, "done {done} > total {total}");
        assert!(
            done >= self.last_done.swap(done, Ordering::Relaxed),
            "progress went backwards"
        );
        self.calls.fetch_add(1, Ordering::Relaxed) + 1 < self.stop_after
    }
}

#[test]
fn cancellation_is_a_typed_error_and_progress_is_monotone() {
    let pts = gen::uniform(200_000, 5);
    let flag = AtomicBool::new(true);
    let e = Triangulation::builder()
        .control(&flag)
        .build(&pts)
        .unwrap_err();
    assert_eq!(e, Error::Cancelled);
    assert_kind(&e, "cancelled");
    // Never cancelling: called at least once on ~400k triangles, the result is valid.
    let never = Counting {
        calls: AtomicU64::new(0),
        last_done: AtomicU64::new(0),
        stop_after: u64::MAX,
    };
    let tri = Triangulation::builder()
        .control(&never)
        .build(&pts)
        .unwrap();
    assert!(never.calls.load(Ordering::Relaxed) >= 1);
    props::assert_triangulation(&pts, None, Duplicates::First, &tri);
    // Cancelling at the second call.
    let second = Counting {
        calls: AtomicU64::new(0),
        last_done: AtomicU64::new(0),
        stop_after: 2,
    };
    assert_eq!(
        Triangulation::builder()
            .control(&second)
            .build(&pts)
            .unwrap_err(),
        Error::Cancelled
    );
    assert_eq!(second.calls.load(Ordering::Relaxed), 2);
}

#[test]
fn a_thread_pool_failure_is_its_own_kind() {
    // (Not provoked: making the system refuse threads would starve the machine.)
    let e = Error::ThreadPool { threads: 4 };
    assert_kind(&e, "thread-pool");
    assert_ne!(e.kind(), Error::Cancelled.kind());
    assert!(e.to_string().contains('4'), "{e}");
}

#[test]
fn names_parse_and_round_trip() {
    for a in Algorithm::ALL {
        assert_eq!(a.name().parse::<Algorithm>().unwrap(), a);
        assert_eq!(a.to_string(), a.name());
    }
    for d in Duplicates::ALL {
        assert_eq!(d.name().parse::<Duplicates>().unwrap(), d);
    }
    let names: Vec<&str> = Algorithm::ALL.iter().map(|a| a.name()).collect();
    assert_eq!(names, ["growth", "paper-a", "paper-b", "paper-c"]);
    let names: Vec<&str> = Duplicates::ALL.iter().map(|d| d.name()).collect();
    assert_eq!(names, ["first", "last", "highest", "lowest"]);
    let e = "Growth".parse::<Algorithm>().unwrap_err();
    assert!(
        e.to_string().contains("growth, paper-a, paper-b, paper-c"),
        "{e}"
    );
    assert!("median".parse::<Duplicates>().is_err());
    assert_eq!(Algorithm::default(), Algorithm::Growth);
    assert_eq!(Duplicates::default(), Duplicates::First);
}

/// The `internal` kind: distinct from `triangle-limit`, one line, naming the algorithm and the
/// broken invariant with its numbers; each invariant has its own kebab-case name.
#[test]
fn internal_errors_name_the_algorithm_and_the_invariant() {
    use tingrow::Invariant;
    let invariants = [
        Invariant::TooFewTriangles {
            made: 3,
            expected: 5,
        },
        Invariant::EdgeUsedTwice { a: 4, b: 7 },
        Invariant::PointMissing { point: 9 },
        Invariant::StartEdge { a: 1, b: 2 },
        Invariant::NoThirdPoint { a: 6, b: 8 },
        Invariant::NotDelaunay { problems: 2 },
    ];
    let mut names = std::collections::BTreeSet::new();
    for invariant in invariants {
        let e = Error::Internal {
            algorithm: Algorithm::PaperA,
            invariant,
        };
        assert_kind(&e, "internal");
        assert_ne!(e.kind(), Error::TriangleLimit { limit: 5 }.kind());
        let msg = e.to_string();
        assert!(msg.starts_with("internal error in paper-a: "), "{msg}");
        for (_, v) in invariant.fields() {
            assert!(msg.contains(&v.to_string()), "{msg} misses {v}");
        }
        let name = invariant.name();
        assert!(
            name.chars().all(|c| c.is_ascii_lowercase() || c == '-'),
            "{name}"
        );
        assert!(names.insert(name), "{name} twice");
    }
}
