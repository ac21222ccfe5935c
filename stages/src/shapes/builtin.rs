//! Parsing `builtin:NAME[:ARG]` names into shapes.

use super::{capsule, creature, icosphere, square_patch, star, torus, Creature, STAR_SPACING};
use crate::mesh::{Mesh, MeshError, MeshErrorKind};

/// The built-in names and what their argument means.
pub const BUILTIN_NAMES: &[(&str, &str)] = &[
    (
        "creature[:H]",
        "symmetric four-legged creature, grid spacing H in [0.01, 0.035] (default 0.03, 7 544 vertices)",
    ),
    (
        "icosphere[:LEVEL]",
        "unit icosphere, LEVEL subdivisions (default 4; 5 gives 10 242 vertices)",
    ),
    (
        "torus[:N]",
        "torus R = 1, r = 0.4, N × N/2 vertices (default N = 64)",
    ),
    (
        "capsule[:N]",
        "capsule r = 0.5, length 2, N vertices per ring (default 48)",
    ),
    (
        "star[:N]",
        "flat star of N alike arms about a round body, N in [3, 12] (default 5): N-fold turns",
    ),
    (
        "patch[:N]",
        "flat unit square, N × N cells, free boundary (default 32)",
    ),
];

/// A built-in mesh, with its ground truth where it has one.
#[derive(Clone, Debug)]
pub struct Builtin {
    /// The mesh.
    pub mesh: Mesh,
    /// The creature's known maps, for `creature`.
    pub creature: Option<Creature>,
}

/// Makes the shape named by `spec` (`creature`, `icosphere:5`, …; the `builtin:` prefix is
/// optional).
///
/// # Errors
/// Unknown name or an argument out of range; the message lists the names.
pub fn builtin(spec: &str) -> Result<Builtin, MeshError> {
    let full = if spec.starts_with("builtin:") {
        spec.to_string()
    } else {
        format!("builtin:{spec}")
    };
    let rest = &full["builtin:".len()..];
    let (name, arg) = match rest.split_once(':') {
        Some((n, a)) => (n, Some(a)),
        None => (rest, None),
    };
    let bad = |msg: String| MeshError::new(&full, None, MeshErrorKind::Syntax(msg));
    let num = |default: f64, lo: f64, hi: f64| -> Result<f64, MeshError> {
        match arg {
            None => Ok(default),
            Some(a) => match a.parse::<f64>() {
                Ok(v) if (lo..=hi).contains(&v) => Ok(v),
                _ => Err(bad(format!(
                    "argument `{a}` must be a number in [{lo}, {hi}]"
                ))),
            },
        }
    };
    let plain = |mesh: Mesh| Builtin {
        mesh,
        creature: None,
    };
    Ok(match name {
        "creature" => {
            let c = creature(num(0.03, 0.01, 0.035)?);
            Builtin {
                mesh: c.mesh.clone(),
                creature: Some(c),
            }
        }
        "icosphere" => plain(icosphere(num(4.0, 0.0, 8.0)? as u32)),
        "torus" => {
            let n = num(64.0, 8.0, 2048.0)? as u32;
            plain(torus(1.0, 0.4, n, (n / 2).max(4)))
        }
        "capsule" => {
            let n = num(48.0, 8.0, 2048.0)? as u32;
            plain(capsule(0.5, 1.0, n, (n / 4).max(2), (n / 2).max(2)))
        }
        "patch" => plain(square_patch(num(32.0, 1.0, 4096.0)? as u32)),
        "star" => plain(star(num(5.0, 3.0, 12.0)? as u32, STAR_SPACING).mesh),
        other => {
            let known: Vec<&str> = BUILTIN_NAMES.iter().map(|(n, _)| *n).collect();
            return Err(bad(format!(
                "unknown built-in shape `{other}` (known: {})",
                known.join(", ")
            )));
        }
    })
}
