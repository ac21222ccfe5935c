//! The .ply reader, then the mesh checks, on arbitrary bytes: an error or a mesh, never a
//! panic, a hang or an allocation the file size does not justify.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    symflow_fuzz::mesh("x.ply", data);
});
