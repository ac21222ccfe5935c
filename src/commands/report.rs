//! `symflow report RUN_DIR [-o DIR]`: the visual report of a run (see [`crate::report`]).

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use faer::Par;

use crate::report::{write_report, ReportError, ReportOptions};
use crate::usage::PlanUsage;

/// Arguments of `symflow report`.
#[derive(Clone, Debug, clap::Args)]
#[command(
    after_help = "The report is static and self-contained: open OUT/index.html from the \
file system, offline. Each item page shows every symmetry rendered from two views, coloured so \
that a point and its image share a colour (grey outside a partial symmetry's region, black on \
the fixed set), |C| as a heatmap, the numbers of symmetries.json, and an interactive WebGL \
view (drag, wheel, click a vertex to see its image). Items that cannot be drawn are listed \
with the reason."
)]
pub struct ReportArgs {
    /// The `--out` folder of a run (holding run.json).
    pub run_dir: PathBuf,
    /// Where the report goes (default: RUN_DIR/report).
    #[arg(long, short)]
    pub out: Option<PathBuf>,
    /// Side of each render in pixels.
    #[arg(long, default_value_t = 400, value_parser = clap::value_parser!(u32).range(16..=4096))]
    pub size: u32,
    /// Score the items against ground truth found beside their sources, when the run folder
    /// has no `eval.json` (`symflow eval RUN_DIR` writes one, and the report shows it).
    #[arg(long)]
    pub eval: bool,
    /// Do not write the interactive view's data (it holds each mesh in full).
    #[arg(long)]
    pub no_viewer: bool,
}

/// Writes the report of `run_dir` into `out` with progress on stderr (a bar on a terminal,
/// a line per item otherwise, nothing when `quiet`); returns the index file.
///
/// # Errors
/// `run_dir` is no run folder (a usage error: nothing is written), or writing failed.
pub fn report(
    run_dir: &Path,
    out: &Path,
    opts: &ReportOptions,
    par: Par,
    quiet: bool,
) -> anyhow::Result<PathBuf> {
    let bar = (!quiet && std::io::stderr().is_terminal()).then(|| {
        let b = indicatif::ProgressBar::new(0);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "    report [{bar:30}] {pos}/{len} items {msg}",
            )
            .expect("template")
            .progress_chars("=> "),
        );
        b
    });
    let progress = |done: usize, total: usize, item: &str| match &bar {
        Some(b) => {
            b.set_length(total as u64);
            b.set_position(done as u64);
            b.set_message(item.to_string());
        }
        None if !quiet => eprintln!("report: {done}/{total} {item}"),
        None => {}
    };
    let summary = write_report(run_dir, out, opts, par, &progress).map_err(|e| match e {
        ReportError::NotARun { .. } => anyhow::anyhow!(PlanUsage(e.to_string())),
        e => anyhow::anyhow!(e),
    })?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    for (item, why) in &summary.not_drawn {
        tracing::warn!("report: {item} not drawn: {why}");
    }
    if !quiet {
        eprintln!(
            "symflow: report of {} items ({} not drawn) in {}",
            summary.drawn + summary.not_drawn.len(),
            summary.not_drawn.len(),
            summary.index.display()
        );
    }
    Ok(summary.index)
}

/// Runs `symflow report`.
///
/// # Errors
/// As [`report`].
pub fn run(args: &ReportArgs, par: Par, quiet: bool) -> anyhow::Result<()> {
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| args.run_dir.join("report"));
    let opts = ReportOptions {
        render_px: args.size as usize,
        eval: args.eval,
        viewer: !args.no_viewer,
        ..ReportOptions::default()
    };
    let index = report(&args.run_dir, &out, &opts, par, quiet)?;
    println!("{}", index.display());
    Ok(())
}
