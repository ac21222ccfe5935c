//! The `symflow` command-line tool.

use clap::{Parser, Subcommand};
use symflow::commands::{
    bench_compare, bench_eigs, bench_engine, bench_paper, bench_pipeline, bench_render,
    bench_shards, cache, eigs, eval, export, merge, report, run,
};
use symflow::exit;

const AFTER_HELP: &str = "\
Exit codes:
  0  success (also when the reader of stdout closes the pipe early, as `| head` does)
  1  a run failed (an item failed, unreadable mesh, solver did not converge, I/O error)
  2  bad usage (unknown flag, invalid value, pipeline or profile errors)
  130 interrupted twice with Ctrl-C

Data goes to stdout, logs and timings to stderr; RUST_LOG (e.g. RUST_LOG=debug) or -v/-q set
the log level.

Examples:
  symflow run default builtin:creature --out out
  symflow run pipelines/symmetry.ron ../shared/data/tosca_5k/meshes --out runs/tosca --jobs 2
  symflow plan default mesh.off --set spec.k=50
  symflow eval out --format table
  symflow eigs builtin:creature -k 50
  symflow eigs shape.off -k 100 --vectors phi.npy
  symflow bench eigs mesh1.off mesh2.off --k 50 100 200 --threads 1";

/// Finds and characterizes the intrinsic symmetries of 3D shapes.
#[derive(Debug, Parser)]
#[command(name = "symflow", version, about, after_help = AFTER_HELP)]
struct Cli {
    /// Worker threads for the numerics (rayon pool and faer); 0 = all cores.
    #[arg(long, global = true, default_value_t = 0)]
    threads: usize,
    /// More log output (-v info, -vv debug).
    #[arg(short, long, global = true, action = clap::ArgAction::Count)]
    verbose: u8,
    /// Only errors on stderr.
    #[arg(short, long, global = true)]
    quiet: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Runs a pipeline over meshes, resuming from checkpoints: only what has no valid
    /// checkpoint is computed. With --shard or --schedule claim, one of many processes
    /// sharing the store and OUT (see docs/cluster.md).
    Run {
        #[command(flatten)]
        args: run::PipelineArgs,
        #[command(flatten)]
        scale: run::ScaleArgs,
    },
    /// Gathers the parts of a sharded or claimed run (run.shard-*.json, run.claim-*.json and
    /// their traces) into one run.json and trace.tsv, and writes the batch-level symmetry
    /// space (symmetry-space.json). `eval` and `report` gather by themselves when needed.
    Merge {
        /// The shared --out folder of the run's processes.
        run_dir: std::path::PathBuf,
    },
    /// Prints, for each item and node, whether it would be a cache hit or run, and why;
    /// runs nothing.
    Plan(run::PipelineArgs),
    /// Checks a pipeline file (kinds, params, ports, types, cycles) without running it.
    Validate {
        /// The pipeline file, or `default`.
        pipeline: String,
        /// Parameter overrides, checked too.
        #[arg(long = "set", value_name = "NODE.PARAM=VALUE")]
        set: Vec<String>,
    },
    /// Lists every stage kind with its ports and default params.
    Stages,
    /// Writes an artifact of a run (eigenvalues, eigenvectors, mesh report, …) as .npy, .txt
    /// or .json, from its checkpoint.
    Export(export::ExportArgs),
    /// Looks at and trims the checkpoint store.
    Cache {
        /// The cache folder (default: as for `run`).
        #[arg(long, global = true)]
        cache: Option<std::path::PathBuf>,
        #[command(subcommand)]
        command: cache::CacheCommand,
    },
    /// Prints a pipeline's DAG as Graphviz dot or Mermaid.
    Dag {
        /// The pipeline file, or `default`.
        pipeline: String,
        /// Output format.
        #[arg(long, value_parser = ["dot", "mermaid"], default_value = "dot")]
        format: String,
    },
    /// The smallest eigenpairs of a mesh's Laplace–Beltrami operator (eigenvalues on stdout).
    Eigs(eigs::EigsArgs),
    /// Scores a run's symmetry maps against ground truth: per mesh and per dataset, the
    /// cumulative error curve, rotation orbits; table, JSON or CSV, and plots.
    Eval(eval::EvalArgs),
    /// Writes a static HTML report of a run: renders of every symmetry, |C| heatmaps, the
    /// symmetry space, evaluation and stage timings, an interactive view.
    Report(report::ReportArgs),
    /// Benchmarks (release builds): `symflow bench eigs MESH...`.
    #[command(subcommand)]
    Bench(BenchCommand),
    /// Lists the built-in shapes (`builtin:NAME[:ARG]`).
    Shapes,
}

#[derive(Debug, Subcommand)]
enum BenchCommand {
    /// Load, Laplacian, factorization, eigensolve and peak memory per mesh and k, optionally
    /// beside the scipy peer.
    Eigs(bench_eigs::BenchEigsArgs),
    /// Engine overhead (items/s on tiny items), a cached rerun against the cold run, and
    /// `--jobs 2` against `--jobs 1`.
    Engine(bench_engine::BenchEngineArgs),
    /// The paper's experiments (Table I, Figs. 3, 6, 7) on the shared benchmark meshes:
    /// tables on stdout, CSV and plots in --out.
    Paper(bench_paper::BenchPaperArgs),
    /// symflow's symmetry 0 beside the Python peer (GIS + ZoomOut) on the same meshes:
    /// time and error against ground truth.
    Compare(bench_compare::BenchCompareArgs),
    /// The whole pipeline per mesh as cold processes: seconds, per-stage seconds, peak RSS;
    /// `--growth` runs tori from 5k to 1M vertices and fits the time's exponent.
    Pipeline(bench_pipeline::BenchPipelineArgs),
    /// N static shards (processes, one thread each) against one process on the same meshes,
    /// cold stores, and the cost of the gather.
    Shards(bench_shards::BenchShardsArgs),
    /// Seconds per view of the report's rasterizer, at a given image size (one core).
    Render(bench_render::BenchRenderArgs),
}

/// `println!` panics when stdout is a pipe whose reader has gone (`symflow cache ls | head -1`).
/// Like other Unix tools, symflow then stops quietly with success; every other panic keeps
/// the default report.
fn exit_quietly_on_broken_pipe() {
    let default = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let payload = info.payload();
        let msg = payload
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| payload.downcast_ref::<&str>().copied())
            .unwrap_or("");
        if msg.starts_with("failed printing to stdout") && msg.contains("Broken pipe") {
            std::process::exit(exit::OK);
        }
        default(info);
    }));
}

/// A binary built for x86-64-v3 (`.cargo/config.toml`) on a CPU without AVX2/FMA would die
/// of an illegal instruction somewhere in the numerics; say so up front instead (exit 2).
fn check_cpu() {
    #[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
    if !(std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma"))
    {
        eprintln!(
            "symflow: error: this binary was built for x86-64-v3 (AVX2 and FMA) and this CPU \
             lacks them; rebuild it for the baseline: RUSTFLAGS=\"-C target-cpu=x86-64\" cargo build --release"
        );
        std::process::exit(2);
    }
}

fn main() {
    check_cpu();
    exit_quietly_on_broken_pipe();
    let cli = Cli::parse();
    let level = if cli.quiet {
        "error"
    } else {
        match cli.verbose {
            0 => "warn",
            1 => "info",
            _ => "debug",
        }
    };
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new(level));
    // Colours only on a terminal, and never with NO_COLOR set (no escape codes in log files).
    let ansi = std::io::IsTerminal::is_terminal(&std::io::stderr())
        && std::env::var_os("NO_COLOR").is_none();
    tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .with_target(false)
        .with_ansi(ansi)
        .init();
    let threads = if cli.threads == 0 {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    } else {
        cli.threads
    };
    if let Err(e) = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build_global()
    {
        eprintln!("symflow: cannot start {threads} threads: {e}");
        std::process::exit(exit::FAILURE);
    }
    let par = if threads == 1 {
        faer::Par::Seq
    } else {
        faer::Par::rayon(threads)
    };
    let result = match &cli.command {
        Command::Merge { run_dir } => merge::run(run_dir, cli.quiet),
        Command::Run { args, scale } => match run::run(args, scale, threads, par, cli.quiet) {
            Ok(true) => Ok(()),
            Ok(false) => std::process::exit(exit::FAILURE),
            Err(e) => Err(e),
        },
        Command::Plan(args) => run::explain(args),
        Command::Validate { pipeline, set } => run::load_plan(pipeline, set, 1).map(|p| {
            println!(
                "{}: ok, {} nodes: {}",
                p.source.name,
                p.nodes.len(),
                p.nodes
                    .iter()
                    .map(|n| format!("{} ({})", n.id, n.stage.kind()))
                    .collect::<Vec<_>>()
                    .join(" -> ")
            );
        }),
        Command::Cache {
            cache: dir,
            command,
        } => {
            let root = symflow::profile::Profile::default().cache_dir(dir.as_deref());
            cache::run(command, &root)
        }
        Command::Export(args) => export::run(args),
        Command::Report(args) => report::run(args, par, cli.quiet),
        Command::Stages => {
            print!("{}", symflow::engine::registry::describe());
            Ok(())
        }
        Command::Dag { pipeline, format } => run::load_plan(pipeline, &[], 1)
            .map(|p| print!("{}", run::dag(&p, format == "mermaid"))),
        Command::Eigs(args) => eigs::run(args, par),
        Command::Eval(args) => match eval::run(args, par) {
            Ok(true) => Ok(()),
            Ok(false) => std::process::exit(exit::FAILURE),
            Err(e) => Err(e),
        },
        Command::Bench(BenchCommand::Eigs(args)) => bench_eigs::run(args, par, threads),
        Command::Bench(BenchCommand::Engine(args)) => bench_engine::run(args),
        Command::Bench(BenchCommand::Paper(args)) => bench_paper::run(args, par),
        Command::Bench(BenchCommand::Compare(args)) => bench_compare::run(args, par, threads),
        Command::Bench(BenchCommand::Render(args)) => bench_render::run(args),
        Command::Bench(BenchCommand::Shards(args)) => bench_shards::run(args),
        Command::Bench(BenchCommand::Pipeline(args)) => bench_pipeline::run(args, threads),
        Command::Shapes => {
            for (name, what) in symflow::stages::shapes::BUILTIN_NAMES {
                println!("builtin:{name:<20} {what}");
            }
            Ok(())
        }
    };
    if let Err(e) = result {
        // A reader that closed the pipe early (`symflow export … | head`) is not a failure.
        let broken_pipe = e.chain().any(|c| {
            c.downcast_ref::<std::io::Error>()
                .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
        });
        if broken_pipe {
            std::process::exit(exit::OK);
        }
        eprintln!("symflow: error: {e:#}");
        let usage = e.downcast_ref::<symflow::usage::PlanUsage>().is_some();
        std::process::exit(if usage { exit::USAGE } else { exit::FAILURE });
    }
}
