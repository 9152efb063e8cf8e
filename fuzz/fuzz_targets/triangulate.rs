//! Fuzz target of the core: bytes → a small point set with degenerate structure
//! (`tingrow_gen::bytes::decode`) → "no panic, and the validator passes" (or the right typed
//! error), plus permutation invariance, the brute-force oracle on tiny sets and growth =
//! paper-c on small ones. The checks are the test suite's own files, included by path.
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "../../crates/tingrow/tests/common/fuzz_case.rs"]
mod fuzz_case;
#[path = "../../crates/tingrow/tests/common/oracle.rs"]
mod oracle;
#[path = "../../crates/tingrow/tests/common/props.rs"]
mod props;

fuzz_target!(|data: &[u8]| {
    fuzz_case::check_bytes(data);
});
