//! `checkpoint` on arbitrary bytes: an error or a value, never a panic or a hang.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    symflow_fuzz::checkpoint(data);
});
