//! `symflow bench shards`: what splitting a batch over processes gains. The same meshes run
//! once as one process, once as N static shards started together and once as N processes
//! claiming items, each process on one thread, every configuration on a cold store; then
//! the gather (`symflow merge`) of the shards. Processes
//! are this binary, started as a user would, so the figures include start-up and store I/O.

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Instant;

use anyhow::Context;

/// Arguments of `symflow bench shards`.
#[derive(Clone, Debug, clap::Args)]
pub struct BenchShardsArgs {
    /// Meshes (files, folders, list files, built-ins); default: 20 generated tori of 800 to
    /// 3 000 vertices.
    pub meshes: Vec<String>,
    /// Shards (processes) against the one process.
    #[arg(long, default_value_t = 2)]
    pub shards: usize,
    /// Pipeline of every process.
    #[arg(long, default_value = "default")]
    pub pipeline: String,
    /// Scratch folder (removed afterwards unless --keep).
    #[arg(long)]
    pub dir: Option<std::path::PathBuf>,
    /// Keep the scratch folder.
    #[arg(long)]
    pub keep: bool,
}

fn symflow_run(args: &BenchShardsArgs, meshes: &[String], out: &Path, cache: &Path) -> Command {
    let mut c = Command::new(std::env::current_exe().expect("the running binary"));
    c.args(["-q", "--threads", "1", "run", &args.pipeline])
        .args(meshes)
        .arg("--out")
        .arg(out)
        .arg("--cache")
        .arg(cache)
        .stdout(Stdio::null());
    c
}

fn check(o: std::process::Output, what: &str) -> anyhow::Result<()> {
    if !o.status.success() {
        anyhow::bail!("{what} failed: {}", String::from_utf8_lossy(&o.stderr));
    }
    Ok(())
}

/// Seconds for `n` processes started at once on one `out` and `cache`, process `i` with the
/// extra flags `flags(i)`.
fn together(
    args: &BenchShardsArgs,
    meshes: &[String],
    out: &Path,
    cache: &Path,
    n: usize,
    what: &str,
    flags: impl Fn(usize) -> Vec<String>,
) -> anyhow::Result<f64> {
    let t = Instant::now();
    let kids = (0..n)
        .map(|i| {
            symflow_run(args, meshes, out, cache)
                .args(flags(i))
                .stderr(Stdio::piped())
                .spawn()
        })
        .collect::<Result<Vec<_>, _>>()?;
    for k in kids {
        check(k.wait_with_output()?, what)?;
    }
    Ok(t.elapsed().as_secs_f64())
}

/// Runs `symflow bench shards`.
///
/// # Errors
/// A run or the merge failed; the scratch folder cannot be used.
pub fn run(args: &BenchShardsArgs) -> anyhow::Result<()> {
    let meshes: Vec<String> = if args.meshes.is_empty() {
        (0..20)
            .map(|i| format!("builtin:torus:{}", 40 + 2 * i))
            .collect()
    } else {
        args.meshes.clone()
    };
    let dir = args.dir.clone().unwrap_or_else(|| {
        std::env::temp_dir().join(format!("symflow-bench-shards-{}", std::process::id()))
    });
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let n = args.shards.max(1);

    let t = Instant::now();
    let o = symflow_run(args, &meshes, &dir.join("one"), &dir.join("cache-one")).output()?;
    let one = t.elapsed().as_secs_f64();
    check(o, "the single process")?;

    let (out, cache) = (dir.join("sharded"), dir.join("cache-sharded"));
    let sharded = together(args, &meshes, &out, &cache, n, "a shard", |i| {
        vec!["--shard".into(), format!("{i}/{n}")]
    })?;
    let (cout, ccache) = (dir.join("claimed"), dir.join("cache-claimed"));
    let claimed = together(
        args,
        &meshes,
        &cout,
        &ccache,
        n,
        "a claiming process",
        |i| {
            vec![
                "--schedule".into(),
                "claim".into(),
                "--worker".into(),
                format!("w{i}"),
            ]
        },
    )?;
    let t = Instant::now();
    let mut merge = Command::new(std::env::current_exe()?);
    check(
        merge.arg("-q").arg("merge").arg(&out).output()?,
        "the merge",
    )?;
    let gather = t.elapsed().as_secs_f64();
    let items_per_shard: Vec<usize> = (0..n)
        .map(|i| {
            std::fs::read(out.join(format!("run.shard-{i}.json")))
                .ok()
                .and_then(|b| serde_json::from_slice::<serde_json::Value>(&b).ok())
                .and_then(|m| m["items"].as_array().map(Vec::len))
                .unwrap_or(0)
        })
        .collect();

    println!("# {}", crate::provenance::Provenance::here().line());
    println!(
        "{} meshes, pipeline {}, every process --threads 1, cold stores",
        meshes.len(),
        args.pipeline
    );
    println!("{:<28} {:>9}", "configuration", "seconds");
    println!("{:<28} {:>9.2}", "1 process", one);
    println!(
        "{:<28} {:>9.2}",
        format!("{n} shards (items {items_per_shard:?})"),
        sharded
    );
    println!("{:<28} {:>9.2}", format!("{n} claiming processes"), claimed);
    println!("{:<28} {:>9.3}", "merge (of the shards)", gather);
    let largest = items_per_shard.iter().copied().max().unwrap_or(0);
    println!(
        "speed-up: shards {:.2}x, with the merge {:.2}x (ideal {n}x on {n}+ cores; {:.2}x for this split, whose largest shard has {largest} of {} items); claims {:.2}x",
        one / sharded,
        one / (sharded + gather),
        meshes.len() as f64 / largest.max(1) as f64,
        meshes.len(),
        one / claimed
    );
    if !args.keep {
        let _ = std::fs::remove_dir_all(&dir);
    }
    Ok(())
}
