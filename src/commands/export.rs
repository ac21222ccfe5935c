//! `symflow export RUN_DIR --item ITEM --node NODE`: any artifact of a run, from its checkpoint,
//! as .npy, .txt or .json, so that it opens in numpy or a text editor.

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::Context;
use symflow_stages::stage::Artifact;

use crate::profile::Profile;
use crate::store::Store;

/// Arguments of `symflow export`.
#[derive(Clone, Debug, clap::Args)]
pub struct ExportArgs {
    /// The `--out` folder of a run (holding run.json).
    pub run_dir: PathBuf,
    /// Item name (a sub-folder of the run).
    #[arg(long)]
    pub item: String,
    /// Node id in the pipeline (not needed with `--what colored`).
    #[arg(long, required_unless_present = "symmetry", default_value = "")]
    pub node: String,
    /// With `--what colored --format ply`: the symmetry (its id in symmetries.json) whose
    /// colouring to write, the report's: a point and its image share a colour.
    #[arg(long, requires = "what")]
    pub symmetry: Option<u64>,
    /// What to write: `evals` / `evecs` for spectra, `report` / `mesh` (OFF) for meshes,
    /// `mass` for operators, `coords` for embeddings and `values` for descriptors (both
    /// `(n_verts, dim)` row-major .npy), `vertices` for samples. Every artifact also exports
    /// whole as `--format json` (samples and votes: the sample ids, candidate pairs with their
    /// support, and the groups). `colored` with `--symmetry ID --format ply`: the loaded
    /// mesh as a binary PLY with the report's per-vertex colours, for MeshLab or Blender.
    #[arg(long)]
    pub what: Option<String>,
    /// Output format (npy for matrices, txt, json).
    #[arg(long, value_parser = ["npy", "txt", "json", "off", "ply"], default_value = "txt")]
    pub format: String,
    /// Output file (default: stdout for txt/json).
    #[arg(long, short)]
    pub output: Option<PathBuf>,
    /// The cache folder of that run (default: the one its run.json records, else as for
    /// `run`).
    #[arg(long)]
    pub cache: Option<PathBuf>,
}

/// The store to read: `--cache`, else the one the run recorded in its run.json, else the
/// default `run` uses.
fn store_of(args: &ExportArgs, manifest: &serde_json::Value) -> std::path::PathBuf {
    match (&args.cache, manifest["profile"]["cache_dir"].as_str()) {
        (Some(flag), _) => flag.clone(),
        (None, Some(recorded)) => std::path::PathBuf::from(recorded),
        (None, None) => Profile::default().cache_dir(None),
    }
}

fn usage(msg: String) -> anyhow::Error {
    anyhow::anyhow!(crate::usage::PlanUsage(msg))
}

/// Runs `symflow export`.
///
/// # Errors
/// Unknown item/node, a missing or invalid checkpoint, an unsupported combination.
pub fn run(args: &ExportArgs) -> anyhow::Result<()> {
    let manifest_path = args.run_dir.join("run.json");
    let manifest = crate::engine::manifest::read_run(&args.run_dir)?;
    let items = manifest["items"].as_array().cloned().unwrap_or_default();
    let item = items
        .iter()
        .find(|i| i["item"] == args.item.as_str())
        .ok_or_else(|| {
            usage(format!(
                "no item `{}` in {} (items: {})",
                args.item,
                manifest_path.display(),
                items
                    .iter()
                    .filter_map(|i| i["item"].as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            ))
        })?;
    if args.what.as_deref() == Some("colored") || args.symmetry.is_some() {
        return export_coloured(args);
    }
    let node = &item["nodes"][&args.node];
    if node.is_null() {
        let nodes: Vec<String> = item["nodes"]
            .as_object()
            .map(|o| o.keys().cloned().collect())
            .unwrap_or_default();
        return Err(usage(format!(
            "no node `{}` for item `{}` (nodes: {})",
            args.node,
            args.item,
            nodes.join(", ")
        )));
    }
    let (Some(kind), Some(key), Some(version)) = (
        node["kind"].as_str(),
        node["key"].as_str(),
        node["stage_version"].as_u64(),
    ) else {
        anyhow::bail!(
            "node `{}` of item `{}` did not finish in that run",
            args.node,
            args.item
        );
    };
    let store_dir = store_of(args, &manifest);
    let store = Store::open(&store_dir).map_err(anyhow::Error::msg)?;
    let record = store.get(kind, version as u32, key).map_err(|m| {
        anyhow::anyhow!(
            "the checkpoint of `{}` for `{}` is not usable ({m:?}) in the store {}; rerun the \
             pipeline, or name the run's store with --cache",
            args.node,
            args.item,
            store_dir.display()
        )
    })?;
    let mut buf: Vec<u8> = Vec::new();
    for artifact in &record.outputs {
        write_artifact(artifact, args.what.as_deref(), &args.format, &mut buf)?;
    }
    match &args.output {
        Some(p) => {
            std::fs::write(p, &buf).with_context(|| format!("cannot write {}", p.display()))?
        }
        None if args.format == "npy" => {
            return Err(usage("--format npy needs --output FILE".into()))
        }
        None => std::io::stdout().write_all(&buf)?,
    }
    Ok(())
}

fn write_artifact(
    a: &Artifact,
    what: Option<&str>,
    format: &str,
    out: &mut Vec<u8>,
) -> anyhow::Result<()> {
    let bad = |what: &str, kind: &str| {
        usage(format!(
            "cannot export `{what}` as {format} from a {kind} artifact"
        ))
    };
    match (a, what.unwrap_or("default"), format) {
        (Artifact::Spectrum(s), "default" | "evals", "txt") => s.evals.iter().for_each(|l| out.extend(format!("{l:.17e}\n").bytes())),
        (Artifact::Spectrum(s), "default" | "evals", "json") => out.extend(serde_json::to_vec(&serde_json::json!({"evals": s.evals, "residuals": s.residuals, "solver": format!("{:?}", s.solver), "notes": s.notes}))?),
        (Artifact::Spectrum(s), "evecs", "npy") => crate::npy::write_f64_matrix(out, &s.evecs, s.n_verts, s.k)?,
        (Artifact::Spectrum(s), "evals", "npy") => crate::npy::write_f64_matrix(out, &s.evals, s.k, 1)?,
        (Artifact::Mesh(m), "default" | "report", "json") => out.extend(serde_json::to_vec_pretty(&m.report)?),
        (Artifact::Mesh(m), "mesh", "off") => symflow_stages::mesh::write_off(&m.mesh, out)?,
        (Artifact::Operators(o), "default" | "mass", "txt") => o.mass.iter().for_each(|m| out.extend(format!("{m:.17e}\n").bytes())),
        (Artifact::Operators(o), "mass", "npy") => crate::npy::write_f64_matrix(out, &o.mass, o.mass.len(), 1)?,
        (Artifact::Embedding(e), "default" | "coords", "npy") => crate::npy::write_f64_matrix_rows(out, &e.coords, e.n_verts, e.dim)?,
        (Artifact::Descriptor(d), "default" | "values", "npy") => crate::npy::write_f64_matrix_rows(out, &d.values, d.n_verts, d.dim)?,
        (Artifact::Samples(s), "default" | "vertices", "txt") => s.vertices.iter().for_each(|v| out.extend(format!("{v}\n").bytes())),
        (Artifact::Embedding(e), "default", "json") => out.extend(serde_json::to_vec(e)?),
        (Artifact::Descriptor(d), "default", "json") => out.extend(serde_json::to_vec(d)?),
        (Artifact::Samples(s), "default", "json") => out.extend(serde_json::to_vec(s)?),
        (Artifact::Votes(v), "default", "json") => out.extend(serde_json::to_vec(v)?),
        (Artifact::Symmetries(s), "default", "json") => out.extend(serde_json::to_vec(s)?),
        (Artifact::Report(r), "default", "json") => out.extend(serde_json::to_vec(r)?),
        (a, w, _) => return Err(bad(w, &a.kind().to_string())),
    }
    Ok(())
}

/// Where a run's item folder is.
pub fn item_dir(run_dir: &Path, item: &str) -> PathBuf {
    run_dir.join(item)
}

/// `--what colored --symmetry ID --format ply`: the item's mesh with the report's colouring of
/// one symmetry, as a binary PLY (to `--output`, which a binary file needs).
fn export_coloured(args: &ExportArgs) -> anyhow::Result<()> {
    let (Some("colored"), Some(id), "ply", Some(path)) = (
        args.what.as_deref(),
        args.symmetry,
        args.format.as_str(),
        args.output.as_ref(),
    ) else {
        return Err(usage(
            "a coloured export is `--what colored --symmetry ID --format ply --output FILE.ply`"
                .into(),
        ));
    };
    // The item's source and load params as `eval` and `report` read them.
    let (name, source, load) = crate::eval::run_items(&args.run_dir)?
        .into_iter()
        .find(|(name, _, _)| *name == args.item)
        .ok_or_else(|| {
            usage(format!(
                "no item `{}` in {}",
                args.item,
                args.run_dir.display()
            ))
        })?;
    let view = crate::report::item::load_item(&args.run_dir, &name, &source, &load)
        .map_err(anyhow::Error::msg)?;
    let sym = view
        .symmetries
        .iter()
        .find(|s| s.id() == id)
        .ok_or_else(|| {
            let ids: Vec<String> = view.symmetries.iter().map(|s| s.id().to_string()).collect();
            usage(format!(
                "item {} has no symmetry {id} (ids: {})",
                args.item,
                ids.join(", ")
            ))
        })?;
    let colours = crate::report::colour::symmetry_colours(&view.mesh.positions, &sym.map, 0.01);
    let mut bytes = Vec::new();
    symflow_stages::mesh::write_ply_coloured(&view.mesh, &colours, &mut bytes)?;
    std::fs::write(path, bytes).with_context(|| format!("cannot write {}", path.display()))?;
    Ok(())
}
