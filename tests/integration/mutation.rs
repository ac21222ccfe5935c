//! A bounded, deterministic mutation run over the bodies of the six cargo-fuzz targets
//! (`symflow::fuzzing`): the mesh readers with the load checks, the pipeline planner (with
//! `--set` overrides), the profile parser and checkpoint decoding, each fed 20,000 mutants
//! (byte flips, insertions, deletions, repeated and truncated spans) of the committed fuzz
//! seeds (`fuzz/seeds/<target>/`) and of seeds built here; and every committed seed replayed
//! through the same bodies. It is no substitute for the coverage-guided runs of `fuzz/README.md`, but it runs
//! in the test suite, so CI replays the targets on every change without installing
//! cargo-fuzz. A panic fails the test with the input saved (or named) for replay.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;

use symflow::engine::plan::{plan, Override};
use symflow::engine::spec::Source;
use symflow::fuzzing;
use symflow::stages::mesh::{clean, write_off, CleanOptions};
use symflow::stages::shapes::icosphere;
use symflow::stages::stage::{Artifact, LoadedMesh};
use symflow::store::{decode_record, encode_checkpoint, Record};

/// The committed seeds of one cargo-fuzz target (`fuzz/seeds/<target>/`), sorted by name.
fn committed_seeds(target: &str) -> Vec<Vec<u8>> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fuzz/seeds")
        .join(target);
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    assert!(!files.is_empty(), "no committed seeds in {}", dir.display());
    files.iter().map(|f| std::fs::read(f).unwrap()).collect()
}

/// `built` followed by the committed seeds of `target`.
fn with_committed(target: &str, built: Vec<Vec<u8>>) -> Vec<Vec<u8>> {
    built.into_iter().chain(committed_seeds(target)).collect()
}

/// Mutants per target.
const MUTANTS: usize = 20_000;

/// xorshift64*: the same mutants on every run.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

/// One to four random edits of `seed`; `tokens` are spliced in as well as random bytes.
fn mutate(seed: &[u8], rng: &mut Rng, tokens: &[&str]) -> Vec<u8> {
    let mut b = seed.to_vec();
    for _ in 0..1 + rng.below(4) {
        let at = rng.below(b.len() + 1);
        match rng.below(6) {
            0 if !b.is_empty() => {
                let i = at.min(b.len() - 1);
                b[i] ^= 1 << rng.below(8);
            }
            1 => b.insert(at, rng.next() as u8),
            2 if at < b.len() => {
                let n = rng.below(16).min(b.len() - at);
                b.drain(at..at + n);
            }
            3 if at < b.len() => {
                let n = rng.below(64).min(b.len() - at);
                let span = b[at..at + n].to_vec();
                b.splice(at..at, span);
            }
            4 if !tokens.is_empty() => {
                let t = tokens[rng.below(tokens.len())].as_bytes();
                b.splice(at..at, t.iter().copied());
            }
            _ => b.truncate(at),
        }
    }
    b
}

/// Feeds `MUTANTS` mutants of `seeds` to `body` (which says whether the input was accepted);
/// on a panic, saves the input and fails. Also fails when fewer than `min_accepted` mutants
/// are accepted: the run would then test the first bytes' checks only.
fn run(
    target: &str,
    seeds: &[Vec<u8>],
    tokens: &[&str],
    min_accepted: usize,
    body: impl Fn(&[u8]) -> bool,
) {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15 ^ target.len() as u64);
    let mut accepted = 0;
    for i in 0..MUTANTS {
        let input = mutate(&seeds[i % seeds.len()], &mut rng, tokens);
        match catch_unwind(AssertUnwindSafe(|| body(&input))) {
            Ok(ok) => accepted += ok as usize,
            Err(_) => {
                let path = std::env::temp_dir().join(format!("symflow-mutant-{target}-{i}"));
                std::fs::write(&path, &input).unwrap();
                panic!(
                    "{target}: mutant {i} panicked; input saved to {}",
                    path.display()
                );
            }
        }
    }
    eprintln!("{target}: {accepted} of {MUTANTS} mutants accepted, none panicked");
    assert!(
        accepted >= min_accepted,
        "{target}: only {accepted} mutants accepted (at least {min_accepted} expected)"
    );
}

#[test]
fn mesh_readers_survive_mutants() {
    let mut off = Vec::new();
    write_off(&icosphere(1), &mut off).unwrap();
    let obj = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvt 0 0\nf 1/1 2/1 3/1\nf 1 3 4\nf -4 -2 -1\n";
    let ply = b"ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n\
property float z\nelement face 3\nproperty list uchar int vertex_indices\nend_header\n\
0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1 2\n3 0 2 3\n4 0 1 3 2\n";
    let mut ply_bin =
        b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty double x\n\
property double y\nproperty double z\nelement face 1\nproperty list uchar uint vertex_indices\n\
end_header\n"
            .to_vec();
    for x in [0.0f64, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0] {
        ply_bin.extend(x.to_le_bytes());
    }
    ply_bin.push(3);
    for v in [0u32, 1, 2] {
        ply_bin.extend(v.to_le_bytes());
    }
    run(
        "off",
        &with_committed("off", vec![off]),
        &["OFF", "COFF", "nan", "-1", "1e308", "#"],
        MUTANTS / 40,
        |d| fuzzing::mesh("m.off", d),
    );
    run(
        "obj",
        &with_committed("obj", vec![obj.to_vec()]),
        &["v ", "f ", "/", "-9", "nan"],
        MUTANTS / 40,
        |d| fuzzing::mesh("m.obj", d),
    );
    run(
        "ply",
        &with_committed("ply", vec![ply.to_vec(), ply_bin]),
        &[
            "element",
            "property",
            "list",
            "binary_big_endian",
            "uint",
            "4294967295",
        ],
        MUTANTS / 80,
        |d| fuzzing::mesh("m.ply", d),
    );
}

#[test]
fn pipeline_and_profile_parsers_survive_mutants() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let read_all = |sub: &str| -> Vec<Vec<u8>> {
        let mut v: Vec<_> = std::fs::read_dir(dir.join(sub))
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|x| x == "ron"))
            .collect();
        v.sort();
        v.iter().map(|p| std::fs::read(p).unwrap()).collect()
    };
    let tokens = [
        "(", ")", "[", "]", "{", "}", ",", ":", "\"", "Some(", "None", "inputs", "params", "kind",
        "fmap", "vote", "zoomout", "-1", "1e400", "nan",
    ];
    run(
        "pipeline",
        &read_all("pipelines"),
        &tokens,
        MUTANTS / 40,
        fuzzing::pipeline,
    );
    // The committed seeds are mostly near misses the fuzzer kept for their coverage (an
    // input a check refuses), so fewer of their mutants plan: a lower bar.
    run(
        "pipeline (committed seeds)",
        &committed_seeds("pipeline"),
        &tokens,
        MUTANTS / 200,
        fuzzing::pipeline,
    );
    // `--set node.param=value` on the default pipeline: the override parser, the params
    // splice (`split_struct`) and the kind's checks on the spliced params.
    let default =
        String::from_utf8(std::fs::read(dir.join("pipelines/symmetry.ron")).unwrap()).unwrap();
    let sets: Vec<Vec<u8>> = [
        "spec.k=50",
        "wks.n_energies=10",
        "vote.eps=0.1",
        "vote.global_agreement=0.7",
        "fmap.zoomout=(commute: 100)",
        "fmap.extrinsic_seeds=3",
        "sample.distance=Heat",
        "mesh.max_vertices=Some(10)",
        "characterize.cluster_gap=0.2",
    ]
    .iter()
    .map(|s| s.as_bytes().to_vec())
    .collect();
    let plan_with = |d: &[u8]| {
        let Some(o) = std::str::from_utf8(d)
            .ok()
            .and_then(|s| Override::parse(s).ok())
        else {
            return false;
        };
        let source = Source {
            name: "symmetry.ron".into(),
            text: default.clone(),
        };
        plan(source, &[o], 1).is_ok()
    };
    for s in &sets {
        assert!(plan_with(s), "seed {} plans", String::from_utf8_lossy(s));
    }
    // The seeds are a dozen bytes, so most mutants break the node or param name: a lower bar.
    run("set", &sets, &tokens, MUTANTS / 80, plan_with);
    run(
        "profile",
        &with_committed("profile", read_all("configs")),
        &tokens,
        MUTANTS / 40,
        fuzzing::profile,
    );
}

#[test]
fn checkpoint_decoding_survives_mutants() {
    let (m, report) = clean(&icosphere(1), "seed", &CleanOptions::default()).unwrap();
    let record = Record::new(vec![Artifact::Mesh(LoadedMesh { mesh: m, report })]).unwrap();
    let file = encode_checkpoint("eigs", 1, "k", &record).unwrap();
    // A whole file: the checksum turns nearly every mutant into a miss (none need be
    // accepted); what is tested is that no header or length field is trusted before it.
    run(
        "checkpoint",
        &with_committed("checkpoint", vec![file.clone()]),
        &[],
        0,
        fuzzing::checkpoint,
    );
    // The payload behind the checksum (magic 8 bytes, header length 4, header), straight
    // into the record decoder, as a hostile file with a matching checksum would reach it.
    let header_len = u32::from_le_bytes(file[8..12].try_into().unwrap()) as usize;
    let payload = file[12 + header_len..].to_vec();
    assert!(decode_record(&payload).is_ok(), "the payload seed decodes");
    run("record", &[payload], &[], MUTANTS / 40, |d| {
        decode_record(d).is_ok()
    });
}

/// A fuzz target's body: whether it accepted the input.
type Body = fn(&[u8]) -> bool;

/// Every committed seed (`fuzz/seeds/<target>/`, `fuzz/README.md`) goes through its target's
/// body once: a change that makes any of them panic fails here, and so does a target whose
/// seeds are missing.
#[test]
fn committed_fuzz_seeds_replay() {
    let bodies: [(&str, Body); 6] = [
        ("off", |d| fuzzing::mesh("x.off", d)),
        ("obj", |d| fuzzing::mesh("x.obj", d)),
        ("ply", |d| fuzzing::mesh("x.ply", d)),
        ("pipeline", fuzzing::pipeline),
        ("profile", fuzzing::profile),
        ("checkpoint", fuzzing::checkpoint),
    ];
    for (target, body) in bodies {
        let seeds = committed_seeds(target);
        let mut accepted = 0;
        for (i, input) in seeds.iter().enumerate() {
            match catch_unwind(AssertUnwindSafe(|| body(input))) {
                Ok(ok) => accepted += usize::from(ok),
                Err(_) => panic!("{target}: committed seed {i} (sorted by name) panicked"),
            }
        }
        eprintln!(
            "{target}: {} committed seeds replayed, {accepted} accepted, none panicked",
            seeds.len()
        );
        // Each set was chosen for coverage from valid inputs and their near misses: some
        // of every target's seeds are accepted, or the target's front door is broken.
        assert!(accepted >= 1, "{target}: no committed seed was accepted");
    }
}
