//! Writes the seed corpus of every fuzz target into `fuzz/corpus/<target>/`, from shapes and
//! files of this repository only (built-in shapes, `pipelines/`, `configs/`, checkpoints of
//! real artifacts): no third-party file is committed or needed.
//!
//!     cargo run --manifest-path fuzz/Cargo.toml --bin make_seeds

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use symflow::store::{encode_checkpoint, Record};
use symflow_stages::eigs::{eigs, EigsOptions};
use symflow_stages::laplacian::{cotan_laplacian, LaplacianOptions};
use symflow_stages::mesh::{clean, write_off, CleanOptions, Mesh};
use symflow_stages::shapes::{icosphere, square_patch, torus};
use symflow_stages::stage::{Artifact, LoadedMesh};

fn put(dir: &Path, name: &str, bytes: &[u8]) {
    std::fs::create_dir_all(dir).unwrap();
    std::fs::write(dir.join(name), bytes).unwrap();
}

fn off_variants(m: &Mesh) -> Vec<Vec<u8>> {
    let mut plain = Vec::new();
    write_off(m, &mut plain).unwrap();
    let text = String::from_utf8(plain.clone()).unwrap();
    let crlf = text.replace('\n', "\r\n");
    let commented = text.replacen("OFF\n", "OFF\n# a comment\n\n", 1);
    let mut coff = format!("COFF\n{} {} 0\n", m.n_verts(), m.n_faces());
    for p in &m.positions {
        let _ = writeln!(coff, "{} {} {} 255 0 0 255", p[0], p[1], p[2]);
    }
    for f in &m.faces {
        let _ = writeln!(coff, "3 {} {} {} 0.5 0.5 0.5", f[0], f[1], f[2]);
    }
    // One quad (fan-triangulated by the reader).
    let quad = "OFF\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n".to_string();
    vec![
        plain,
        crlf.into_bytes(),
        commented.into_bytes(),
        coff.into_bytes(),
        quad.into_bytes(),
    ]
}

fn obj_variants(m: &Mesh) -> Vec<Vec<u8>> {
    let mut plain = String::from("# generated\no shape\n");
    for p in &m.positions {
        let _ = writeln!(plain, "v {} {} {}", p[0], p[1], p[2]);
    }
    let _ = writeln!(plain, "vt 0 0\nvn 0 0 1");
    for f in &m.faces {
        let _ = writeln!(
            plain,
            "f {}/1/1 {}/1/1 {}/1/1",
            f[0] + 1,
            f[1] + 1,
            f[2] + 1
        );
    }
    let negative = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf -4 -3 -2 -1\n".to_string();
    vec![plain.into_bytes(), negative.into_bytes()]
}

fn ply_variants(m: &Mesh) -> Vec<Vec<u8>> {
    let header = |format: &str, scalar: &str, index: &str| {
        format!(
            "ply\nformat {format} 1.0\ncomment generated\nelement vertex {}\nproperty {scalar} x\nproperty {scalar} y\nproperty {scalar} z\nproperty uchar red\nelement face {}\nproperty list uchar {index} vertex_indices\nend_header\n",
            m.n_verts(),
            m.n_faces()
        )
    };
    let mut ascii = header("ascii", "float", "int");
    for p in &m.positions {
        let _ = writeln!(ascii, "{} {} {} 7", p[0], p[1], p[2]);
    }
    for f in &m.faces {
        let _ = writeln!(ascii, "3 {} {} {}", f[0], f[1], f[2]);
    }
    let binary = |big: bool, double: bool| {
        let mut b = header(
            if big {
                "binary_big_endian"
            } else {
                "binary_little_endian"
            },
            if double { "double" } else { "float" },
            "uint",
        )
        .into_bytes();
        for p in &m.positions {
            for &x in p {
                match (big, double) {
                    (true, true) => b.extend(x.to_be_bytes()),
                    (false, true) => b.extend(x.to_le_bytes()),
                    (true, false) => b.extend((x as f32).to_be_bytes()),
                    (false, false) => b.extend((x as f32).to_le_bytes()),
                }
            }
            b.push(7);
        }
        for f in &m.faces {
            b.push(3);
            for &v in f {
                b.extend(if big {
                    v.to_be_bytes()
                } else {
                    v.to_le_bytes()
                });
            }
        }
        b
    };
    vec![
        ascii.into_bytes(),
        binary(false, false),
        binary(true, true),
        binary(false, true),
    ]
}

/// `text` (a shipped pipeline, one node per line) with every node's params written out in
/// full from its kind's defaults, so that the fuzzer starts inside every nested param (a
/// `vote.global` field, an `fmap.dense_sizes` list) instead of having to build it.
fn with_full_params(text: &str) -> String {
    let kinds = symflow::engine::registry::kinds();
    let mut out = String::new();
    for line in text.lines() {
        let kind = line
            .split_once("kind: \"")
            .and_then(|(_, rest)| rest.split_once('"'))
            .and_then(|(k, _)| kinds.iter().find(|info| info.kind == k));
        match (kind, line.trim_end().strip_suffix("),")) {
            (Some(info), Some(node)) => {
                let node = node.split_once(", params:").map_or(node, |(head, _)| head);
                let _ = writeln!(out, "{node}, params: {}),", info.defaults);
            }
            _ => {
                let _ = writeln!(out, "{line}");
            }
        }
    }
    out
}

fn main() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let corpus = root.join("corpus");
    let shapes = [icosphere(1), square_patch(3), torus(1.0, 0.3, 8, 5)];
    for (i, m) in shapes.iter().enumerate() {
        for (j, b) in off_variants(m).iter().enumerate() {
            put(&corpus.join("off"), &format!("seed-{i}-{j}.off"), b);
        }
        for (j, b) in obj_variants(m).iter().enumerate() {
            put(&corpus.join("obj"), &format!("seed-{i}-{j}.obj"), b);
        }
        for (j, b) in ply_variants(m).iter().enumerate() {
            put(&corpus.join("ply"), &format!("seed-{i}-{j}.ply"), b);
        }
    }
    for (dir, target) in [("pipelines", "pipeline"), ("configs", "profile")] {
        for e in std::fs::read_dir(root.join("..").join(dir)).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "ron") {
                let name = p.file_name().unwrap().to_string_lossy().into_owned();
                let text = std::fs::read_to_string(&p).unwrap();
                if target == "pipeline" {
                    put(
                        &corpus.join(target),
                        &format!("full-{name}"),
                        with_full_params(&text).as_bytes(),
                    );
                }
                put(&corpus.join(target), &name, text.as_bytes());
            }
        }
    }
    // One node of each kind alone with its full default params: short inputs in which most
    // bytes are params, so mutations reach each kind's param checks (`Stage::new`) often.
    for info in symflow::engine::registry::kinds() {
        let text = format!(
            "Pipeline(version: 1, nodes: [(id: \"n\", kind: \"{}\", params: {})])\n",
            info.kind, info.defaults
        );
        put(
            &corpus.join("pipeline"),
            &format!("kind-{}.ron", info.kind),
            text.as_bytes(),
        );
    }
    // Checkpoints of real artifacts: a mesh and a spectrum.
    let (mesh, report) = clean(&icosphere(1), "seed", &CleanOptions::default()).unwrap();
    let ops = cotan_laplacian(&mesh, &LaplacianOptions::default()).unwrap();
    let spec = eigs(
        &ops,
        &EigsOptions {
            k: 6,
            ..Default::default()
        },
        faer::Par::Seq,
    )
    .unwrap();
    let records = [
        Record::new(vec![Artifact::Mesh(LoadedMesh { mesh, report })]).unwrap(),
        Record::new(vec![Artifact::Spectrum(spec)]).unwrap(),
    ];
    for (i, r) in records.iter().enumerate() {
        put(
            &corpus.join("checkpoint"),
            &format!("seed-{i}.bin"),
            &encode_checkpoint("eigs", 1, "k", r).unwrap(),
        );
    }
    eprintln!("wrote the seed corpus under {}", corpus.display());
}
