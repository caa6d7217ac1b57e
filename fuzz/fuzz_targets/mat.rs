#![no_main]
//! The MATLAB MAT reader (v5, v6, v7 compressed) on arbitrary bytes: a typed error or
//! a consistent table, never a panic, a hang or an allocation beyond the inflated file
//! (see `pmm::front::robustness`).
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Err(e) = pmm::front::robustness::tank_file(true, data) {
        panic!("{e}");
    }
});
