//! `fmap`: one functional map and dense vertex map per voted symmetry.

use super::checks::{above, non_negative, share};
use crate::fmap::{symmetry_maps, FmapOptions};
use crate::input;
use crate::stage::{Artifact, ArtifactKind, ParamsError, Port, Stage, StageCtx, StageError};

/// The `fmap` stage.
pub struct FmapStage {
    opts: FmapOptions,
}

impl Stage for FmapStage {
    const KIND: &'static str = "fmap";
    const VERSION: u32 = 6;
    const DOC: &'static str =
        "functional map per symmetry (least squares + ZoomOut for the global one, grown regions for partial ones)";
    const INPUTS: &'static [Port] = &[
        Port::new("mesh", ArtifactKind::Mesh),
        Port::new("spectrum", ArtifactKind::Spectrum),
        Port::new("embedding", ArtifactKind::Embedding),
        Port::new("votes", ArtifactKind::Votes),
    ];
    const OUTPUTS: &'static [Port] = &[Port::new("symmetries", ArtifactKind::Symmetries)];
    type Params = FmapOptions;

    fn new(opts: FmapOptions) -> Result<Self, ParamsError> {
        let z = &opts.zoomout;
        if z.k_init.is_empty() || z.k_init.iter().any(|&k| k == 0 || k > z.k_final) || z.step == 0 {
            return Err(ParamsError::invalid(
                "zoomout",
                "needs a non-empty k_init list with 1 ≤ k_init ≤ k_final, and step ≥ 1",
            ));
        }
        for (field, x) in [
            ("zoomout.switch_margin", z.switch_margin),
            ("zoomout.mu", z.mu),
            ("zoomout.prefer_reflection", z.prefer_reflection),
            ("zoomout.commute", z.commute),
            ("partial_mu", opts.partial_mu),
            ("promote_ratio", opts.promote_ratio),
        ] {
            non_negative(field, x)?;
        }
        let p = &opts.partial;
        above("partial.growth", p.growth, 1.0)?;
        above("partial.r0", p.r0, 0.0)?;
        above("partial.max_distortion", p.max_distortion, 0.0)?;
        share("promote_coverage", opts.promote_coverage)?;
        if z.samples == 0 {
            return Err(ParamsError::invalid(
                "zoomout.samples",
                "must be at least 1",
            ));
        }
        if p.probe < 2 {
            return Err(ParamsError::invalid(
                "partial.probe",
                "must be at least 2 (distortion is measured on pairs)",
            ));
        }
        if opts.partial_k == 0 {
            return Err(ParamsError::invalid("partial_k", "must be at least 1"));
        }
        if opts.extrinsic_seeds > 3 {
            return Err(ParamsError::invalid(
                "extrinsic_seeds",
                format!(
                    "must be 0 to 3 (a shape has three principal planes), got {}",
                    opts.extrinsic_seeds
                ),
            ));
        }
        Ok(Self { opts })
    }

    fn run(&self, inputs: &[&Artifact], cx: &StageCtx<'_>) -> Result<Vec<Artifact>, StageError> {
        let mesh = input!(inputs, 0, Mesh, "mesh");
        let spec = input!(inputs, 1, Spectrum, "spectrum");
        let emb = input!(inputs, 2, Embedding, "embedding");
        let votes = input!(inputs, 3, Votes, "votes");
        if spec.n_verts != mesh.mesh.n_verts() || emb.n_verts != spec.n_verts {
            return Err(StageError::Numerics(format!(
                "inputs disagree: mesh {} vertices, spectrum {}, embedding {}",
                mesh.mesh.n_verts(),
                spec.n_verts,
                emb.n_verts
            )));
        }
        cx.check_cancelled()?;
        let s = symmetry_maps(&mesh.mesh, spec, emb, votes, &self.opts);
        Ok(vec![Artifact::Symmetries(s)])
    }
}

#[cfg(test)]
mod tests {
    use super::super::checks::{assert_each_spoil_is_refused, Spoil};
    use super::FmapStage;
    use crate::fmap::FmapOptions;

    #[test]
    fn every_bad_value_is_refused_and_the_defaults_pass() {
        let bad: [Spoil<FmapOptions>; 12] = [
            ("zoomout.mu", |o| o.zoomout.mu = f64::NAN),
            ("zoomout.commute", |o| o.zoomout.commute = -1.0),
            ("zoomout.switch_margin", |o| {
                o.zoomout.switch_margin = f64::INFINITY
            }),
            ("zoomout.samples", |o| o.zoomout.samples = 0),
            ("zoomout", |o| o.zoomout.k_init = vec![]),
            ("partial.growth", |o| o.partial.growth = f64::NAN),
            ("partial.r0", |o| o.partial.r0 = 0.0),
            ("partial.max_distortion", |o| {
                o.partial.max_distortion = -0.1
            }),
            ("partial.probe", |o| o.partial.probe = 1),
            ("promote_coverage", |o| o.promote_coverage = 1.5),
            ("promote_ratio", |o| o.promote_ratio = f64::NAN),
            ("extrinsic_seeds", |o| o.extrinsic_seeds = 4),
        ];
        assert_each_spoil_is_refused::<FmapStage>(&bad);
    }
}
