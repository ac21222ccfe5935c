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

/// Each number, boolean and `None` of `defaults` (a kind's canonical params), one at a time,
/// swapped for a value that a param check should refuse or that sits on a boundary (`None`
/// for `Some` of one): one seed per (value, replacement), so that the fuzzer starts next to
/// every branch of every `Stage::new` check instead of having to find each by mutation.
fn one_bad_value(defaults: &str) -> Vec<String> {
    const NUMBERS: [&str; 7] = ["0", "-1", "0.5", "1", "1e300", "NaN", "4294967297"];
    let bytes = defaults.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        let starts_value = i > 0 && matches!(bytes[i - 1], b' ' | b'[' | b'(');
        let c = bytes[i];
        if starts_value && (c.is_ascii_digit() || (c == b'-' && i + 1 < bytes.len())) {
            let end = (i + 1..bytes.len())
                .find(|&j| !matches!(bytes[j], b'0'..=b'9' | b'.' | b'e' | b'E' | b'-' | b'+'))
                .unwrap_or(bytes.len());
            for n in NUMBERS.iter().filter(|n| **n != &defaults[i..end]) {
                out.push(format!("{}{n}{}", &defaults[..i], &defaults[end..]));
            }
            i = end;
        } else if starts_value && defaults[i..].starts_with("None") {
            for n in NUMBERS {
                out.push(format!("{}Some({n}){}", &defaults[..i], &defaults[i + 4..]));
            }
            i += 4;
        } else if starts_value && defaults[i..].starts_with("true") {
            out.push(format!("{}false{}", &defaults[..i], &defaults[i + 4..]));
            i += 4;
        } else if starts_value && defaults[i..].starts_with("false") {
            out.push(format!("{}true{}", &defaults[..i], &defaults[i + 5..]));
            i += 5;
        } else {
            i += 1;
        }
    }
    out
}

/// Each field's value of `defaults` (top-level and nested), one at a time, replaced by a
/// value of each other RON type, and once written twice: one seed per (field, type) and per
/// field, so that the fuzzer starts in every error path of the params' derived deserializers
/// (a string where a number is expected, a list where a struct is, a duplicate field)
/// instead of building each by mutation.
fn one_wrong_type(defaults: &str) -> Vec<String> {
    const VALUES: [&str; 16] = [
        "\"s\"", "true", "[]", "[1, 2]", "[\"s\"]", "[-1]", "[1.5]", "()", "(x: 1)", "'c'",
        "Some(1)", "{}", "Ident", "1", "-1.5", "None",
    ];
    let bytes = defaults.as_bytes();
    let mut out = Vec::new();
    for (at, _) in defaults.match_indices(": ") {
        let key_start = defaults[..at]
            .rfind(|c: char| !(c.is_alphanumeric() || c == '_'))
            .map_or(0, |i| i + 1);
        if key_start == at {
            continue;
        }
        let start = at + 2;
        let mut depth = 0i32;
        let mut end = start;
        while end < bytes.len() {
            match bytes[end] {
                b'(' | b'[' | b'{' => depth += 1,
                b')' | b']' | b'}' if depth == 0 => break,
                b')' | b']' | b'}' => depth -= 1,
                b',' | b'\n' if depth == 0 => break,
                _ => {}
            }
            end += 1;
        }
        let old = defaults[start..end].trim();
        for v in VALUES.iter().filter(|v| **v != old) {
            out.push(format!("{}{v}{}", &defaults[..start], &defaults[end..]));
        }
        // The field twice (serde's duplicate-field error, one branch per field).
        out.push(format!(
            "{}{}, {}",
            &defaults[..key_start],
            &defaults[key_start..end],
            &defaults[key_start..]
        ));
    }
    out
}

/// The default pipeline followed by a NUL and `--set` overrides (the `pipeline` target's
/// second part): per node, every top-level param set to its default, and each set alone to
/// `-1`; then an unknown param, an unknown node and a value that is not RON.
fn override_variants(pipeline: &str) -> Vec<String> {
    let kinds = symflow::engine::registry::kinds();
    let mut out = Vec::new();
    for line in pipeline.lines() {
        let field = |key: &str| {
            line.split_once(&format!("{key}: \""))
                .and_then(|(_, rest)| rest.split_once('"'))
                .map(|(v, _)| v)
        };
        let (Some(id), Some(kind)) = (field("(id"), field("kind")) else {
            continue;
        };
        let Some(info) = kinds.iter().find(|k| k.kind == kind) else {
            continue;
        };
        let compact = info
            .defaults
            .split_whitespace()
            .collect::<Vec<_>>()
            .join(" ");
        let params = symflow::engine::plan::split_struct(&compact).unwrap_or_default();
        let all: Vec<String> = params
            .iter()
            .map(|(k, v)| format!("{id}.{k}={v}"))
            .collect();
        out.push(format!("{pipeline}\0{}\n", all.join("\n")));
        for (k, _) in &params {
            out.push(format!("{pipeline}\0{id}.{k}=-1\n"));
        }
    }
    for set in [
        "fmap.nope=1",
        "zz.k=1",
        "spec.k=(",
        "spec.k=100\nspec.k=50",
        "=",
        "a.=b",
    ] {
        out.push(format!("{pipeline}\0{set}\n"));
    }
    out
}

/// RON strings that reach the parser's corners: every escape (and bad ones), raw and byte
/// strings, a line continuation, non-ASCII text, an empty string.
const STRING_CORNERS: &[&str] = &[
    r#""/tmp/a b/\"q\"/\\/\n\r\t\0""#,
    r#""\u{41}\u{1F600}\x41\x7f\'""#,
    r#""\u{110000}""#,
    r#""\u{D800}""#,
    r#""\x80""#,
    r#""\q""#,
    r#""line\
    continued""#,
    r##"r#"raw "quoted" \n"#"##,
    r###"r##"raw "# inside"##"###,
    r#"r"raw""#,
    r#"b"bytes""#,
    r#"b"\x00\xff\n\u{41}""#,
    r##"br#"raw bytes"#"##,
    r#""é ü 日本""#,
    r#""""#,
];

/// RON integers: every base, separators, signs, the bounds of `u64` and beyond, and values of
/// other types where an integer is expected.
const INTEGER_CORNERS: &[&str] = &[
    "0x10",
    "0o17",
    "0b101",
    "0xFF_FF",
    "1_000",
    "+3",
    "255",
    "256",
    "65536",
    "4294967296",
    "18446744073709551615",
    "18446744073709551616",
    "-1",
    "-9223372036854775809",
    "2.0",
    "1e3",
    "'a'",
];

/// RON floats: exponents, a missing integer or fraction part, separators, signed infinities
/// and NaN, overflow to infinity, and an integer in another base where a float is expected.
const FLOAT_CORNERS: &[&str] = &[
    "1e-3", "1E+3", ".5", "5.", "1_0.2_5", "-inf", "+NaN", "-0.0", "1e400", "0x10", "7", "1.0.0",
];

/// Run profiles that reach RON's corners from the start: every string of [`STRING_CORNERS`]
/// in `cache_dir`, every number of [`INTEGER_CORNERS`] in `jobs`, `Some` spelled out and
/// implied, the struct name, nested comments, an unknown field.
fn profile_variants() -> Vec<String> {
    let fields = |cache: &str, number: &str| {
        format!(
            "(\n    jobs: {number},\n    workers: 0,\n    cache_dir: {cache},\n    max_file_bytes: 2147483648,\n    max_memory: None,\n)\n"
        )
    };
    let mut out: Vec<String> = STRING_CORNERS
        .iter()
        .map(|s| fields(&format!("Some({s})"), "2"))
        .collect();
    out.push(fields(r#""implicit""#, "2"));
    for number in INTEGER_CORNERS {
        out.push(fields("None", number));
    }
    out.push(format!(
        "#![enable(implicit_some)]\n{}",
        fields(r#""/tmp/x""#, "1")
    ));
    out.push(format!(
        "#![enable(unwrap_newtypes)]\n{}",
        fields("None", "1")
    ));
    out.push(format!("Profile{}", fields("None", "1")));
    out.push("/* a /* nested */ comment */ (jobs: 1) // tail".into());
    out.push("(jobs: 1, workers: 1, unknown: 3)".into());
    out.push("(max_memory: Some(8589934592), max_file_bytes: 0)".into());
    out.push("()".into());
    out
}

/// The default pipeline with RON's corners where the planner reads them, so that the fuzzer
/// starts in the parser paths that a long run found late: each of [`STRING_CORNERS`] as a
/// node id, an input port and an input source; each of [`INTEGER_CORNERS`] as `eigs.k` and
/// of [`FLOAT_CORNERS`] as `wks.variance`; every extension, the struct name left out or
/// misspelt, comments between all tokens, trailing commas dropped; and plans of many nodes
/// (one `load` feeding 40 `laplacian`s, and the same ids twice).
fn ron_corner_variants(pipeline: &str) -> Vec<String> {
    let mut out = Vec::new();
    for s in STRING_CORNERS {
        out.push(pipeline.replacen(r#"(id: "mesh""#, &format!("(id: {s}"), 1));
        out.push(pipeline.replacen(
            r#"{"mesh": "mesh.mesh"}"#,
            &format!("{{{s}: \"mesh.mesh\"}}"),
            1,
        ));
        out.push(pipeline.replacen(r#"{"mesh": "mesh.mesh"}"#, &format!("{{\"mesh\": {s}}}"), 1));
    }
    for n in INTEGER_CORNERS {
        out.push(pipeline.replacen("k: 100", &format!("k: {n}"), 1));
    }
    for x in FLOAT_CORNERS {
        out.push(pipeline.replacen("variance: 7.0", &format!("variance: {x}"), 1));
    }
    for ext in [
        "implicit_some",
        "unwrap_newtypes",
        "unwrap_variant_newtypes",
        "explicit_struct_names",
        "implicit_some, unwrap_newtypes",
        "no_such_extension",
    ] {
        out.push(format!("#![enable({ext})]\n{pipeline}"));
    }
    out.push(pipeline.replacen("Pipeline(", "(", 1));
    out.push(pipeline.replacen("Pipeline(", "Pipelin(", 1));
    out.push(pipeline.replace(", ", " /* a /* nested */ comment */ , // line\n "));
    out.push(pipeline.replace(",\n", "\n"));
    out.push(pipeline.replace(": ", " :\t\r\n "));
    let body = |n: usize| -> Vec<String> {
        let mut nodes = vec![node("mesh", "load", None, &[])];
        nodes.extend((0..n).map(|i| {
            node(
                &format!("ops{i}"),
                "laplacian",
                None,
                &[("mesh", "mesh.mesh".into())],
            )
        }));
        nodes
    };
    out.push(pipeline_file(&body(40)));
    out.push(pipeline_file(&[body(20), body(20)].concat()));
    out
}

/// The integer widths RON reads, in bits (`i8`/`u8` … `i64`/`u64`).
const WIDTHS: [u32; 4] = [8, 16, 32, 64];

/// The largest unsigned and signed values of a `bits`-wide integer (`255`, `127` for 8).
fn max_of_width(bits: u32) -> (i128, i128) {
    ((1i128 << bits) - 1, (1i128 << (bits - 1)) - 1)
}

/// `v` as a sign (`"-"` or `""`) and its magnitude, to write in any base.
fn sign_and_magnitude(v: i128) -> (&'static str, u128) {
    (if v < 0 { "-" } else { "" }, v.unsigned_abs())
}

/// Numbers with RON's type suffixes (`255u8`, `-0x80i8`, `1.5f32`, `inff64`, `-NaNf32`): for
/// each integer width the bounds and one past them, in decimal and hex; every float literal
/// with `f32` and `f64`; an overflow to infinity in `f32`; and the near misses (a suffix run
/// into an identifier, `i128` without RON's `integer128`, `f16`, a bad digit before a
/// suffix). RON parses a suffixed number in its own width and converts it afterwards, one
/// branch per (suffix, target type), which a long run otherwise finds one pair at a time.
fn typed_numbers() -> Vec<String> {
    let mut out = Vec::new();
    for bits in WIDTHS {
        let (umax, imax) = max_of_width(bits);
        for (suffix, values) in [
            (format!("u{bits}"), vec![0, umax, umax + 1, -1]),
            (
                format!("i{bits}"),
                vec![0, imax, imax + 1, -imax - 1, -imax - 2],
            ),
        ] {
            for v in values {
                let (sign, m) = sign_and_magnitude(v);
                out.push(format!("{sign}{m}{suffix}"));
                out.push(format!("{sign}0x{m:X}{suffix}"));
            }
        }
    }
    for literal in ["inf", "+inf", "-inf", "NaN", "+NaN", "-NaN"] {
        for suffix in ["f32", "f64"] {
            out.push(format!("{literal}{suffix}"));
        }
    }
    for x in [
        "1.5f32",
        "1.5f64",
        "1e39f32",
        "1e-50f32",
        "1e308f64",
        "1_000.5f64",
        "1.f32",
        ".5f64",
        "2f32",
        "-2f64",
        "1.0f16",
        "1.0f32x",
        "inff32x",
        "1u8x",
        "1i128",
        "1u128",
        "0x1Gu8",
        "_1u8",
        "1_u8",
        "0b2i8",
        "-0u8",
        "1.5u8",
        "1e3i32",
    ] {
        out.push(x.to_string());
    }
    out
}

/// The bounds of every integer width RON tries (`i8` … `u64`) and the values one past them,
/// and the values that overflow in the multiplication by the base instead, each in every base
/// (`0x`, `0o`, `0b`, decimal), with a sign and with `_` separators: RON reads
/// a number of unknown type (a node's `params` before its kind is known) as the narrowest
/// width that holds it, one parse per width, each with its own overflow branch, which a
/// long run otherwise finds one width and base at a time.
fn integer_bounds() -> Vec<String> {
    let mut values: Vec<i128> = Vec::new();
    for bits in WIDTHS {
        let (umax, imax) = max_of_width(bits);
        values.extend([umax, umax + 1, imax, imax + 1, -imax - 1, -imax - 2]);
        // One digit too many, so that the overflow comes in the multiplication by the base
        // rather than in the addition of the last digit (`256` against `260` for `u8`).
        for base in [10i128, 16, 8, 2] {
            values.extend([(umax / base + 1) * base, -((imax + 1) / base + 1) * base]);
        }
    }
    // `256` is both one past `u8` and its overflow in the multiplication by 2, 8 and 16.
    values.sort_unstable();
    values.dedup();
    let mut out = Vec::new();
    for v in values {
        let (sign, m) = sign_and_magnitude(v);
        let digits = [
            format!("{m}"),
            format!("0x{m:X}"),
            format!("0o{m:o}"),
            format!("0b{m:b}"),
        ];
        for d in digits {
            let grouped: String = d
                .chars()
                .enumerate()
                .flat_map(|(i, c)| (i > 2 && i % 3 == 0).then_some('_').into_iter().chain([c]))
                .collect();
            out.push(format!("{sign}{d}"));
            if grouped != d {
                out.push(format!("{sign}{grouped}"));
            }
        }
        if v >= 0 {
            out.push(format!("+{m}"));
        }
    }
    out
}

/// Pipelines that take each of the planner's graph checks, built from the registry's ports
/// (a long run found a node downstream of a cycle only after 164 M executions): every
/// output of every kind wired to every input of every kind (a match or a type mismatch, and
/// each stage's port lists read); a self-loop per kind; cycles of 2, 3 and 5 nodes, alone,
/// behind a tail of one and two nodes, twice, and beside a valid chain; each malformed or
/// dangling reference; a port the kind does not have; an input given twice; no node at all;
/// versions other than 1.
fn graph_variants(pipeline: &str) -> Vec<String> {
    let kinds = symflow::engine::registry::kinds();
    let wired = |id: &str, kind: &str, inputs: &[(&str, String)]| node(id, kind, None, inputs);
    let mut out = Vec::new();
    for consumer in &kinds {
        for port in consumer.inputs {
            for producer in &kinds {
                for o in producer.outputs {
                    out.push(pipeline_file(&[
                        wired("p", producer.kind, &[]),
                        wired("c", consumer.kind, &[(port.name, format!("p.{}", o.name))]),
                    ]));
                }
            }
        }
    }
    // A kind whose first input can take the output of its own kind's first output port
    // (type aside: cycles are found before types are checked).
    let looping: Vec<_> = kinds
        .iter()
        .filter(|k| !k.inputs.is_empty() && !k.outputs.is_empty())
        .collect();
    for k in &looping {
        let (p, o) = (k.inputs[0].name, k.outputs[0].name);
        out.push(pipeline_file(&[wired(
            "a",
            k.kind,
            &[(p, format!("a.{o}"))],
        )]));
    }
    let k = looping[0];
    let (p, o) = (k.inputs[0].name, k.outputs[0].name);
    let ring = |prefix: &str, len: usize| -> Vec<String> {
        (0..len)
            .map(|i| {
                let next = format!("{prefix}{}.{o}", (i + 1) % len);
                wired(&format!("{prefix}{i}"), k.kind, &[(p, next)])
            })
            .collect()
    };
    let source = wired("mesh", "load", &[]);
    for len in [2, 3, 5] {
        out.push(pipeline_file(&ring("a", len)));
        let mut tail = vec![wired("t", k.kind, &[(p, format!("a0.{o}"))])];
        tail.extend(ring("a", len));
        out.push(pipeline_file(&tail));
        let mut tail2 = vec![
            wired("u", k.kind, &[(p, format!("t.{o}"))]),
            wired("t", k.kind, &[(p, format!("a1.{o}"))]),
        ];
        tail2.extend(ring("a", len));
        out.push(pipeline_file(&tail2));
        let mut two = ring("a", len);
        two.extend(ring("b", len));
        out.push(pipeline_file(&two));
        let mut beside = vec![
            source.clone(),
            wired("ops", "laplacian", &[("mesh", "mesh.mesh".into())]),
        ];
        beside.extend(ring("a", len));
        out.push(pipeline_file(&beside));
    }
    for reference in [
        "mesh",
        "nope.mesh",
        "mesh.nope",
        ".mesh",
        "mesh.",
        "a.b.c",
        "",
        "mesh.mesh.mesh",
        "ops.mesh",
    ] {
        out.push(pipeline.replacen("\"mesh.mesh\"", &format!("\"{reference}\""), 1));
    }
    out.push(pipeline.replacen("{\"mesh\": \"mesh.mesh\"}", "{\"nope\": \"mesh.mesh\"}", 1));
    out.push(pipeline.replacen(
        "{\"mesh\": \"mesh.mesh\"}",
        "{\"mesh\": \"mesh.mesh\", \"mesh\": \"mesh.mesh\"}",
        1,
    ));
    out.push(pipeline.replacen("{\"mesh\": \"mesh.mesh\"}", "{}", 1));
    out.push(pipeline_file(&[wired(
        "mesh",
        "load",
        &[("mesh", "mesh.mesh".into())],
    )]));
    out.push(pipeline_file(&[]));
    out.push(pipeline_file(&[source.clone(), source.clone(), source]));
    for v in ["0", "2", "4294967296", "-1"] {
        out.push(pipeline.replacen("version: 1", &format!("version: {v}"), 1));
    }
    out
}

/// A pipeline file of `nodes` (each from [`node`]), version 1.
fn pipeline_file(nodes: &[String]) -> String {
    format!("Pipeline(version: 1, nodes: [\n{}])\n", nodes.concat())
}

/// One node's line of a pipeline file: its `id`, `kind`, `params` (RON text) if any and its
/// `inputs` (port, `"node.port"`) if any.
fn node(id: &str, kind: &str, params: Option<&str>, inputs: &[(&str, String)]) -> String {
    let mut line = format!("    (id: \"{id}\", kind: \"{kind}\"");
    if let Some(params) = params {
        let _ = write!(line, ", params: {params}");
    }
    if !inputs.is_empty() {
        let ins: Vec<String> = inputs
            .iter()
            .map(|(p, r)| format!("\"{p}\": \"{r}\""))
            .collect();
        let _ = write!(line, ", inputs: {{{}}}", ins.join(", "));
    }
    line + "),\n"
}

/// A pipeline of one node `n` of `kind` with `params`: short inputs in which most bytes are
/// params.
fn one_node(kind: &str, params: &str) -> String {
    pipeline_file(&[node("n", kind, Some(params), &[])])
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
        put(
            &corpus.join("pipeline"),
            &format!("kind-{}.ron", info.kind),
            one_node(info.kind, &info.defaults).as_bytes(),
        );
    }
    for info in symflow::engine::registry::kinds() {
        for (prefix, vary) in [
            ("bad", one_bad_value as fn(&str) -> Vec<String>),
            ("type", one_wrong_type),
        ] {
            for (i, params) in vary(&info.defaults).iter().enumerate() {
                put(
                    &corpus.join("pipeline"),
                    &format!("{prefix}-{}-{i}.ron", info.kind),
                    one_node(info.kind, params).as_bytes(),
                );
            }
        }
    }
    // Every field a node can have, then each of the file's fields given a wrong type.
    let every_field = "Pipeline(version: 1, nodes: [\n    (id: \"mesh\", kind: \"load\", workers: Some(1), error_strategy: Some(retry(2)), keep: Some(final)),\n    (id: \"ops\", kind: \"laplacian\", inputs: {\"mesh\": \"mesh.mesh\"}, params: (mass: Lumped), error_strategy: Some(keep_going), keep: Some(none)),\n])\n";
    put(
        &corpus.join("pipeline"),
        "every-field.ron",
        every_field.as_bytes(),
    );
    for (i, text) in one_wrong_type(every_field).iter().enumerate() {
        put(
            &corpus.join("pipeline"),
            &format!("type-spec-{i}.ron"),
            text.as_bytes(),
        );
    }
    let default = std::fs::read_to_string(root.join("../pipelines/symmetry.ron")).unwrap();
    for (i, text) in override_variants(&default).iter().enumerate() {
        put(
            &corpus.join("pipeline"),
            &format!("set-{i}.ron"),
            text.as_bytes(),
        );
    }
    // Each integer bound as a param of unknown type (read as RON first) that is also a
    // `usize` (`eigs.k`) and once where a float is expected (`wks.variance`).
    for (i, n) in integer_bounds().iter().enumerate() {
        for (kind, params) in [
            ("eigs", format!("(k: {n})")),
            ("wks", format!("(variance: {n})")),
        ] {
            put(
                &corpus.join("pipeline"),
                &format!("int-{kind}-{i}.ron"),
                one_node(kind, &params).as_bytes(),
            );
        }
    }
    // Each suffixed number where a `usize` (`eigs.k`), an `f64` (`wks.variance`), an
    // `Option<f64>` (`load.degenerate_ratio`), a list of `usize` (`fmap.zoomout.k_init`) and
    // the file's `u32` (`version`) are read.
    for (i, n) in typed_numbers().iter().enumerate() {
        for (name, text) in [
            ("eigs", one_node("eigs", &format!("(k: {n})"))),
            ("wks", one_node("wks", &format!("(variance: {n})"))),
            (
                "ratio",
                one_node("load", &format!("(degenerate_ratio: Some({n}))")),
            ),
            (
                "list",
                one_node("fmap", &format!("(zoomout: (k_init: [8, {n}]))")),
            ),
            (
                "version",
                one_node("load", "()").replacen("version: 1", &format!("version: {n}"), 1),
            ),
        ] {
            put(
                &corpus.join("pipeline"),
                &format!("typed-{name}-{i}.ron"),
                text.as_bytes(),
            );
        }
    }
    for (i, text) in graph_variants(&default).iter().enumerate() {
        put(
            &corpus.join("pipeline"),
            &format!("graph-{i}.ron"),
            text.as_bytes(),
        );
    }
    for (i, text) in ron_corner_variants(&default).iter().enumerate() {
        put(
            &corpus.join("pipeline"),
            &format!("ron-{i}.ron"),
            text.as_bytes(),
        );
    }
    for (i, text) in profile_variants().iter().enumerate() {
        put(
            &corpus.join("profile"),
            &format!("corner-{i}.ron"),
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
