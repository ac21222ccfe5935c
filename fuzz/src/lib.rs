//! Shared bodies of the fuzz targets (each target is one call), so that a crash found by
//! `cargo fuzz` can be replayed as a plain test of the same function.

use symflow::engine::plan::{plan, Override};
use symflow::engine::spec::Source;
use symflow::profile::Profile;
use symflow::store::decode_checkpoint;
use symflow_stages::mesh::{clean, parse_mesh_bytes, peek_counts, CleanOptions};

/// Parses `data` as the mesh format of `name`'s extension and, when that succeeds, runs
/// the checks and repairs of loading.
pub fn mesh(name: &str, data: &[u8]) {
    let _ = peek_counts(name, data);
    if let Ok(m) = parse_mesh_bytes(name, data) {
        let _ = clean(&m, name, &CleanOptions::default());
    }
}

/// Parses and checks a pipeline file and, after its first NUL byte, `--set` overrides, one
/// per line (`node.param=value`, as given on the command line): an input without a NUL is a
/// pipeline file alone.
pub fn pipeline(data: &[u8]) {
    let (file, sets) = match data.iter().position(|&b| b == 0) {
        Some(at) => (&data[..at], &data[at + 1..]),
        None => (data, &[][..]),
    };
    let (Ok(text), Ok(sets)) = (std::str::from_utf8(file), std::str::from_utf8(sets)) else {
        return;
    };
    let overrides: Vec<Override> = sets
        .lines()
        .filter_map(|line| Override::parse(line).ok())
        .collect();
    let _ = plan(
        Source {
            name: "fuzz.ron".into(),
            text: text.to_string(),
        },
        &overrides,
        1,
    );
}

/// Parses a run profile.
pub fn profile(data: &[u8]) {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = Profile::parse("fuzz.ron", text);
    }
}

/// Decodes checkpoint bytes, both through the full verification and straight into the
/// payload decoder behind the checksum (a hostile file can carry a matching checksum).
pub fn checkpoint(data: &[u8]) {
    let _ = decode_checkpoint(data, "eigs", 1, "k");
    let _ = symflow::store::decode_record(data);
}
