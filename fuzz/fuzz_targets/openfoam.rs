#![no_main]
//! The openfoam record reader on arbitrary bytes: a typed error or a finite result, never a
//! panic or a hang (see `pmm::front::robustness`).
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Err(e) = pmm::front::robustness::record(pmm::front::robustness::Reader::OpenFoam, data) {
        panic!("{e}");
    }
});
