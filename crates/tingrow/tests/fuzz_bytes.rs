//! The fuzz target's check (`tingrow_testkit::fuzz_case`) inside the test suite: on random byte
//! strings (proptest, 256 cases), on the fuzz seeds, and — ignored by default — as a long
//! run for `scripts/fuzz.sh` when cargo-fuzz cannot run (`TINGROW_FUZZ_SECONDS`).

use proptest::prelude::*;
use proptest::test_runner::{RngAlgorithm, TestRng, TestRunner};
use tingrow_testkit::{fuzz_case, sets};

fn bytes() -> impl Strategy<Value = Vec<u8>> {
    prop::collection::vec(any::<u8>(), 0..600)
}

proptest! {
    #![proptest_config(sets::config(256))]

    #[test]
    fn random_byte_strings_pass_the_fuzz_check(data in bytes()) {
        fuzz_case::check_bytes(&data);
    }
}

/// Every seed of the fuzz corpus passes (the seeds cover each record type and scale mode).
#[test]
fn fuzz_seeds_pass_the_fuzz_check() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz/seeds");
    let mut count = 0;
    for entry in std::fs::read_dir(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display())) {
        let path = entry.unwrap().path();
        let data = std::fs::read(&path).unwrap();
        let case = tingrow_testkit::bytes::decode(&data);
        assert!(
            case.points.len() >= 3,
            "{}: seed decodes to {} points",
            path.display(),
            case.points.len()
        );
        fuzz_case::check_bytes(&data);
        count += 1;
    }
    assert!(count >= 10, "expected the fuzz seeds in {}", dir.display());
}

/// The long run behind `make fuzz` without nightly: batches of random byte strings, each batch
/// from a fresh seed, until `TINGROW_FUZZ_SECONDS` (default 600) have passed.
#[test]
#[ignore = "long run: scripts/fuzz.sh"]
fn long_random_byte_run() {
    let secs: u64 = std::env::var("TINGROW_FUZZ_SECONDS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(600);
    let start = std::time::Instant::now();
    let mut cases = 0u64;
    let mut batch = 0u64;
    while start.elapsed().as_secs() < secs {
        let seed: [u8; 32] = std::array::from_fn(|k| {
            ((start.elapsed().as_nanos() as u64)
                .wrapping_mul(0x9e37_79b9_7f4a_7c15)
                .wrapping_add(batch)
                >> (k % 8 * 8)) as u8
                ^ k as u8
        });
        let config = ProptestConfig {
            cases: 2000,
            ..ProptestConfig::default()
        };
        let mut runner =
            TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &seed));
        runner
            .run(&bytes(), |data| {
                fuzz_case::check_bytes(&data);
                Ok(())
            })
            .unwrap_or_else(|e| panic!("batch {batch}: {e}"));
        cases += 2000;
        batch += 1;
    }
    eprintln!(
        "fuzz fallback: {cases} cases in {:.0} s",
        start.elapsed().as_secs_f64()
    );
    assert!(cases > 0);
}
