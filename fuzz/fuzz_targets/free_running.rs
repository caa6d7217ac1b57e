#![no_main]
//! The free-running record reader (hsva, csv, table) on arbitrary bytes, and what a
//! record shows: a typed error or finite channels, never a panic or a hang (see
//! `pmm::front::robustness::free_record`).
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Err(e) = pmm::front::robustness::free_record(data) {
        panic!("{e}");
    }
});
