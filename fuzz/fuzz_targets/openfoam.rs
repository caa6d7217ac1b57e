#![no_main]
//! The openfoam record reader on arbitrary bytes: a typed error or a finite result, never a
//! panic or a hang (see `pmm::robustness`).
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Err(e) = pmm::robustness::record(pmm::robustness::Reader::OpenFoam, data) {
        panic!("{e}");
    }
});
