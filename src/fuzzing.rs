//! The bodies of the cargo-fuzz targets (`fuzz/`), here so that three callers run the same
//! code on the same bytes: the coverage-guided targets, the test suite's bounded mutation run
//! (`tests/integration/mutation.rs`) and its replay of the kept corpus (`fuzz/grown/`).
//!
//! Each body takes arbitrary bytes and must return, never panic or hang; it says whether
//! the input was accepted (parsed, or planned), which the mutation run counts so that it
//! knows its mutants reach past the first checks.

use crate::engine::plan::{plan, Override};
use crate::engine::spec::Source;
use crate::profile::Profile;
use crate::store::{decode_checkpoint, decode_record};
use symflow_stages::mesh::{clean, parse_mesh_bytes, peek_counts, CleanOptions};

/// The `off`, `obj` and `ply` targets: parses `data` as the mesh format of `name`'s
/// extension (after the header peek used for memory admission) and, when that succeeds,
/// runs the checks and repairs of loading. Accepted when the mesh parses.
pub fn mesh(name: &str, data: &[u8]) -> bool {
    let _ = peek_counts(name, data);
    match parse_mesh_bytes(name, data) {
        Ok(m) => {
            let _ = clean(&m, name, &CleanOptions::default());
            true
        }
        Err(_) => false,
    }
}

/// The `pipeline` target: parses and checks a pipeline file and, after its first NUL byte,
/// `--set` overrides, one per line (`node.param=value`, as given on the command line); an
/// input without a NUL is a pipeline file alone. Accepted when it plans.
pub fn pipeline(data: &[u8]) -> bool {
    let (file, sets) = match data.iter().position(|&b| b == 0) {
        Some(at) => (&data[..at], &data[at + 1..]),
        None => (data, &[][..]),
    };
    let (Ok(text), Ok(sets)) = (std::str::from_utf8(file), std::str::from_utf8(sets)) else {
        return false;
    };
    let overrides: Vec<Override> = sets
        .lines()
        .filter_map(|line| Override::parse(line).ok())
        .collect();
    let source = Source {
        name: "fuzz.ron".into(),
        text: text.to_string(),
    };
    plan(source, &overrides, 1).is_ok()
}

/// The `profile` target: parses a run profile. Accepted when it parses.
pub fn profile(data: &[u8]) -> bool {
    std::str::from_utf8(data).is_ok_and(|text| Profile::parse("fuzz.ron", text).is_ok())
}

/// The `checkpoint` target: decodes checkpoint bytes, both through the full verification
/// and straight into the payload decoder behind the checksum (a hostile file can carry a
/// matching checksum). Accepted when the full verification passes.
pub fn checkpoint(data: &[u8]) -> bool {
    let verified = decode_checkpoint(data, "eigs", 1, "k").is_ok();
    let _ = decode_record(data);
    verified
}
