//! `symflow eigs MESH -k K`: the smallest eigenpairs of one mesh's Laplace–Beltrami operator.

use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

use symflow_stages::eigs::{eigs_with_stats, EigsOptions, SolverKind};
use symflow_stages::laplacian::{cotan_laplacian, LaplacianOptions, MassKind};
use symflow_stages::mesh::{CleanOptions, ReadOptions};

use crate::input::load_mesh;

/// Arguments of `symflow eigs`.
#[derive(Clone, Debug, clap::Args)]
pub struct EigsArgs {
    /// A mesh file (.off, .obj, .ply) or a built-in shape such as `builtin:creature`,
    /// `builtin:icosphere:5` (see `symflow shapes`).
    pub mesh: String,
    /// Number of eigenpairs (the smallest).
    #[arg(short, long, default_value_t = 100)]
    pub k: usize,
    /// Write the eigenvectors Φ as a (n_verts, k) float64 .npy file (M-orthonormal columns).
    #[arg(long, value_name = "FILE.npy")]
    pub vectors: Option<PathBuf>,
    /// Mass matrix: barycentric `lumped` or mixed `voronoi` (Meyer et al. 2003).
    #[arg(long, value_enum, default_value_t = Mass::Lumped)]
    pub mass: Mass,
    /// Keep the mesh's own area (by default M is scaled to total area 1).
    #[arg(long)]
    pub no_normalize_area: bool,
    /// Solver: `auto` (shift-invert, dense for tiny meshes), `shift-invert` or `dense`.
    #[arg(long, value_enum, default_value_t = Solver::Auto)]
    pub solver: Solver,
    /// Shift, relative to the total area (σ = shift / area).
    #[arg(long, default_value_t = -0.01, allow_hyphen_values = true)]
    pub shift: f64,
    /// Block size of the Krylov method.
    #[arg(long, default_value_t = EigsOptions::default().block_size)]
    pub block_size: usize,
    /// Krylov subspace dimension (0: automatic, max(2k, k + 4·block) + block).
    #[arg(long, default_value_t = 0)]
    pub subspace: usize,
    /// Convergence tolerance: a Ritz pair counts as converged when its Krylov residual is at
    /// most `tol · θ` (θ the shift-inverted eigenvalue).
    #[arg(long, default_value_t = EigsOptions::default().tol)]
    pub tol: f64,
}

/// `--mass` values.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum Mass {
    /// Barycentric lumped mass.
    Lumped,
    /// Mixed Voronoi areas.
    Voronoi,
}

/// `--solver` values.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum Solver {
    /// Shift-invert, dense for tiny meshes (logged).
    Auto,
    /// Shift-invert block Krylov–Schur.
    ShiftInvert,
    /// Dense eigensolve.
    Dense,
}

impl From<Mass> for MassKind {
    fn from(m: Mass) -> Self {
        match m {
            Mass::Lumped => MassKind::Lumped,
            Mass::Voronoi => MassKind::Voronoi,
        }
    }
}

impl From<Solver> for SolverKind {
    fn from(s: Solver) -> Self {
        match s {
            Solver::Auto => SolverKind::Auto,
            Solver::ShiftInvert => SolverKind::ShiftInvert,
            Solver::Dense => SolverKind::Dense,
        }
    }
}

/// Runs `symflow eigs`: eigenvalues on stdout, one per line; timings and notes on stderr.
///
/// # Errors
/// Loading, assembly, solver or output errors.
pub fn run(args: &EigsArgs, par: faer::Par) -> anyhow::Result<()> {
    let t0 = Instant::now();
    let loaded = load_mesh(
        &args.mesh,
        &ReadOptions::default(),
        &CleanOptions::default(),
    )?;
    let t_load = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let lap = LaplacianOptions {
        mass: args.mass.into(),
        normalize_area: !args.no_normalize_area,
    };
    let ops =
        cotan_laplacian(&loaded.mesh, &lap).map_err(|e| anyhow::anyhow!("{}: {e}", args.mesh))?;
    let t_lap = t1.elapsed().as_secs_f64();
    let opts = EigsOptions {
        k: args.k,
        shift: args.shift,
        solver: args.solver.into(),
        block_size: args.block_size,
        subspace: args.subspace,
        tol: args.tol,
        ..Default::default()
    };
    let (spectrum, stats) =
        eigs_with_stats(&ops, &opts, par).map_err(|e| anyhow::anyhow!("{}: {e}", args.mesh))?;
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    for l in &spectrum.evals {
        writeln!(out, "{l:.17e}")?;
    }
    out.flush()?;
    if let Some(path) = &args.vectors {
        let mut f = std::io::BufWriter::new(
            std::fs::File::create(path)
                .map_err(|e| anyhow::anyhow!("cannot create {}: {e}", path.display()))?,
        );
        crate::npy::write_f64_matrix(&mut f, &spectrum.evecs, spectrum.n_verts, spectrum.k)?;
        f.flush()?;
    }
    let max_res = spectrum.max_relative_residual();
    eprintln!(
        "{}: {} vertices, {} faces; load {:.3}s, laplacian {:.3}s, factor {:.3}s, eigensolve {:.3}s; {:?}, {} restarts, {} block solves, max residual/max(1,λ) {:.1e}",
        args.mesh,
        loaded.mesh.n_verts(),
        loaded.mesh.n_faces(),
        t_load,
        t_lap,
        stats.factor_seconds,
        stats.iterate_seconds,
        spectrum.solver,
        spectrum.restarts,
        spectrum.block_solves,
        max_res
    );
    Ok(())
}
