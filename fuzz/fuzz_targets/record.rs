#![no_main]
//! Every record format of pmm's list on arbitrary bytes: the first byte picks the
//! format (`RecordFormat::ALL`, modulo its length), the rest is the record; a typed
//! error or a finite result, never a panic, a hang or an allocation beyond the file
//! (see `pmm::front::robustness::any_record`). A new format is fuzzed with no change
//! here.
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Err(e) = pmm::front::robustness::any_record(data) {
        panic!("{e}");
    }
});
