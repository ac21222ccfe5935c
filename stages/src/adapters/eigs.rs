//! `eigs` (shift-invert Krylov–Schur) and `eigs_dense`: the smallest eigenpairs.

use super::checks::{above, ensure};
use crate::eigs::{eigs, EigsOptions, SolverKind, Spectrum};
use crate::laplacian::Operators;
use crate::stage::{ParamsError, StageCtx, StageError};

stage!(
    /// The `eigs` stage.
    EigsStage(EigsOptions) = "eigs" v 1, [operators: Operators] -> spectrum: Spectrum,
    check, compute, "smallest k eigenpairs of L φ = λ M φ (shift-invert block Krylov–Schur)"
);

/// `eigs_dense` is `eigs` with the dense solver, whatever `solver` says.
fn check_dense(opts: &mut EigsOptions) -> Result<(), ParamsError> {
    opts.solver = SolverKind::Dense;
    check(opts)
}

stage!(
    /// `eigs_dense`: the same ports, always the dense solver (for small meshes and as a
    /// reference).
    EigsDenseStage(EigsOptions) = "eigs_dense" v 1, [operators: Operators] -> spectrum: Spectrum,
    check_dense, compute,
    "smallest k eigenpairs by a dense solve (O(n³); small meshes, references)"
);

fn check(opts: &mut EigsOptions) -> Result<(), ParamsError> {
    ensure("k", opts.k >= 1, "must be at least 1")?;
    let shift_ok = opts.shift < 0.0 && opts.shift.is_finite();
    ensure("shift", shift_ok, "must be negative and finite")?;
    above("tol", opts.tol, 0.0)?;
    ensure("block_size", opts.block_size >= 1, "must be at least 1")?;
    // The dense solver has no Krylov subspace: the param is unused there.
    let krylov = opts.solver != SolverKind::Dense;
    if krylov && opts.subspace != 0 && opts.subspace < opts.k + opts.block_size {
        return Err(ParamsError::invalid(
            "subspace",
            format!(
                "must be 0 (chosen from k) or at least k + block_size = {}, got {}",
                opts.k + opts.block_size,
                opts.subspace
            ),
        ));
    }
    Ok(())
}

/// The solve checks for cancellation before it starts (it cannot stop midway).
fn compute(opts: &EigsOptions, ops: &Operators, cx: &StageCtx<'_>) -> Result<Spectrum, StageError> {
    cx.check_cancelled()?;
    eigs(ops, opts, cx.par).map_err(StageError::numerics)
}
