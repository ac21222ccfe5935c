//! `eigs` (shift-invert Krylov–Schur) and `eigs_dense`: the smallest eigenpairs.

use super::checks::above;
use crate::eigs::{eigs, EigsOptions, SolverKind};
use crate::input;
use crate::stage::{Artifact, ArtifactKind, ParamsError, Port, Stage, StageCtx, StageError};

fn check(opts: &EigsOptions) -> Result<(), ParamsError> {
    if opts.k == 0 {
        return Err(ParamsError::invalid("k", "must be at least 1"));
    }
    if !(opts.shift < 0.0 && opts.shift.is_finite()) {
        return Err(ParamsError::invalid("shift", "must be negative and finite"));
    }
    above("tol", opts.tol, 0.0)?;
    if opts.block_size == 0 {
        return Err(ParamsError::invalid("block_size", "must be at least 1"));
    }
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

fn run_eigs(
    opts: &EigsOptions,
    inputs: &[&Artifact],
    cx: &StageCtx<'_>,
) -> Result<Vec<Artifact>, StageError> {
    let ops = input!(inputs, 0, Operators, "operators");
    cx.check_cancelled()?;
    let s = eigs(ops, opts, cx.par).map_err(|e| StageError::Numerics(e.to_string()))?;
    Ok(vec![Artifact::Spectrum(s)])
}

const INPUTS: &[Port] = &[Port::new("operators", ArtifactKind::Operators)];
const OUTPUTS: &[Port] = &[Port::new("spectrum", ArtifactKind::Spectrum)];

/// The `eigs` stage.
pub struct EigsStage {
    opts: EigsOptions,
}

impl Stage for EigsStage {
    const KIND: &'static str = "eigs";
    const VERSION: u32 = 1;
    const DOC: &'static str =
        "smallest k eigenpairs of L φ = λ M φ (shift-invert block Krylov–Schur)";
    const INPUTS: &'static [Port] = INPUTS;
    const OUTPUTS: &'static [Port] = OUTPUTS;
    type Params = EigsOptions;

    fn new(opts: EigsOptions) -> Result<Self, ParamsError> {
        check(&opts)?;
        Ok(Self { opts })
    }

    fn run(&self, inputs: &[&Artifact], cx: &StageCtx<'_>) -> Result<Vec<Artifact>, StageError> {
        run_eigs(&self.opts, inputs, cx)
    }
}

/// `eigs_dense`: the same ports, always the dense solver (for small meshes and as a reference).
pub struct EigsDenseStage {
    opts: EigsOptions,
}

impl Stage for EigsDenseStage {
    const KIND: &'static str = "eigs_dense";
    const VERSION: u32 = 1;
    const DOC: &'static str =
        "smallest k eigenpairs by a dense solve (O(n³); small meshes, references)";
    const INPUTS: &'static [Port] = INPUTS;
    const OUTPUTS: &'static [Port] = OUTPUTS;
    type Params = EigsOptions;

    fn new(mut opts: EigsOptions) -> Result<Self, ParamsError> {
        opts.solver = SolverKind::Dense;
        check(&opts)?;
        Ok(Self { opts })
    }

    fn run(&self, inputs: &[&Artifact], cx: &StageCtx<'_>) -> Result<Vec<Artifact>, StageError> {
        run_eigs(&self.opts, inputs, cx)
    }
}

#[cfg(test)]
mod tests {
    use super::super::checks::{assert_each_spoil_is_refused, Spoil};
    use super::{EigsDenseStage, EigsStage};
    use crate::eigs::{EigsOptions, SolverKind};
    use crate::stage::Stage;

    #[test]
    fn every_bad_value_is_refused_and_the_defaults_pass() {
        let bad: [Spoil<EigsOptions>; 5] = [
            ("k", |o| o.k = 0),
            ("shift", |o| o.shift = 0.0),
            ("tol", |o| o.tol = f64::INFINITY),
            ("block_size", |o| o.block_size = 0),
            ("subspace", |o| o.subspace = o.k + o.block_size - 1),
        ];
        assert_each_spoil_is_refused::<EigsStage>(&bad);
    }

    #[test]
    fn a_small_subspace_is_no_error_where_the_dense_solver_runs() {
        let small = EigsOptions {
            subspace: 1,
            ..EigsOptions::default()
        };
        assert!(EigsStage::new(small.clone()).is_err());
        assert!(EigsDenseStage::new(small.clone()).is_ok());
        let dense = EigsOptions {
            solver: SolverKind::Dense,
            ..small
        };
        assert!(EigsStage::new(dense).is_ok());
    }
}
