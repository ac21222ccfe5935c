//! The default pipeline's chain as one function (`pipelines/symmetry.ron` without the
//! engine: no checkpoints, no channels): laplacian → eigs → bdm, wks → sample → vote → fmap →
//! characterize, with each stage's time.

use std::time::Instant;

use faer::Par;

use crate::bdm::{biharmonic_embedding, BdmOptions, Embedding};
use crate::characterize::{characterize, CharacterizeOptions, SymmetryReport};
use crate::descriptors::{wks, Descriptor, WksOptions};
use crate::eigs::{eigs, EigsOptions, Spectrum};
use crate::fmap::{symmetry_maps, FmapOptions};
use crate::laplacian::{cotan_laplacian, LaplacianOptions};
use crate::mesh::Mesh;
use crate::sample::{farthest_point_sampling, SampleOptions, Samples};
use crate::vote::{vote, VoteOptions, Votes};

/// Every stage's parameters; the defaults are those of `pipelines/symmetry.ron`.
#[derive(Clone, Debug)]
pub struct DetectOptions {
    /// `laplacian`.
    pub laplacian: LaplacianOptions,
    /// `eigs` (k = 200: the functional maps' final size; `bdm` and `wks` use the first 100).
    pub eigs: EigsOptions,
    /// `bdm`.
    pub bdm: BdmOptions,
    /// `wks`.
    pub wks: WksOptions,
    /// `sample`.
    pub sample: SampleOptions,
    /// `vote`.
    pub vote: VoteOptions,
    /// `fmap`.
    pub fmap: FmapOptions,
    /// `characterize`.
    pub characterize: CharacterizeOptions,
}

impl Default for DetectOptions {
    /// As `pipelines/symmetry.ron`: 200 eigenpairs, of which the embedding and the WKS (and
    /// so the sampling and the vote) use the first [`DESCRIPTOR_K`].
    fn default() -> Self {
        Self {
            laplacian: LaplacianOptions::default(),
            eigs: EigsOptions {
                k: SPECTRUM_K,
                ..EigsOptions::default()
            },
            bdm: BdmOptions {
                k: Some(DESCRIPTOR_K),
                ..BdmOptions::default()
            },
            wks: WksOptions {
                k: Some(DESCRIPTOR_K),
                ..WksOptions::default()
            },
            sample: SampleOptions::default(),
            vote: VoteOptions::default(),
            fmap: FmapOptions::default(),
            characterize: CharacterizeOptions::default(),
        }
    }
}

/// Eigenpairs of the default pipeline: ZoomOut's dense iterations grow the functional map to
/// this size (`ZoomOutOptions::dense_sizes`). 100 and 200 are the sensitivity table's rows
/// (`docs/sensitivity.md`): 200 lowers every dataset's mean error, at 0.40 s instead of 0.28 s
/// on a 5k mesh and 4.3 s instead of 3.0 s on TOSCA michael0 (52k vertices).
pub const SPECTRUM_K: usize = 200;
/// Eigenpairs of the biharmonic embedding and the WKS in the default pipeline: the vote's
/// inputs, as measured and tuned before the spectrum grew to [`SPECTRUM_K`].
pub const DESCRIPTOR_K: usize = 100;

/// What the chain computed for one mesh.
pub struct Detection {
    /// The spectrum.
    pub spectrum: Spectrum,
    /// The biharmonic embedding.
    pub embedding: Embedding,
    /// The WKS.
    pub descriptor: Descriptor,
    /// The samples.
    pub samples: Samples,
    /// The votes.
    pub votes: Votes,
    /// The characterized symmetries (id 0: the main global one).
    pub report: SymmetryReport,
    /// `(stage, wall seconds)` in order.
    pub timings: Vec<(&'static str, f64)>,
}

/// A stage of the chain failed.
#[derive(Debug, thiserror::Error)]
#[error("{stage}: {message}")]
pub struct DetectError {
    /// The stage kind.
    pub stage: &'static str,
    /// Its error.
    pub message: String,
}

/// Runs the chain on `mesh`.
///
/// # Errors
/// The first stage that failed, with its message.
pub fn detect_symmetries(
    mesh: &Mesh,
    opts: &DetectOptions,
    par: Par,
) -> Result<Detection, DetectError> {
    let mut timings = Vec::new();
    let mut timed =
        |stage: &'static str, t: Instant| timings.push((stage, t.elapsed().as_secs_f64()));
    let t = Instant::now();
    let ops = cotan_laplacian(mesh, &opts.laplacian).map_err(at("laplacian"))?;
    timed("laplacian", t);
    let t = Instant::now();
    let spectrum = eigs(&ops, &opts.eigs, par).map_err(at("eigs"))?;
    timed("eigs", t);
    let t = Instant::now();
    let embedding = biharmonic_embedding(&spectrum, &opts.bdm).map_err(at("bdm"))?;
    timed("bdm", t);
    let t = Instant::now();
    let descriptor = wks(&spectrum, &opts.wks).map_err(at("wks"))?;
    timed("wks", t);
    let t = Instant::now();
    let samples =
        farthest_point_sampling(mesh, &embedding, &opts.sample, par).map_err(at("sample"))?;
    timed("sample", t);
    let t = Instant::now();
    let votes = vote(&embedding, &descriptor, &samples.vertices, &opts.vote).map_err(at("vote"))?;
    timed("vote", t);
    let t = Instant::now();
    let syms = symmetry_maps(mesh, &spectrum, &embedding, &votes, &opts.fmap);
    timed("fmap", t);
    let t = Instant::now();
    let report = characterize(mesh, &embedding, &syms, &opts.characterize);
    timed("characterize", t);
    Ok(Detection {
        spectrum,
        embedding,
        descriptor,
        samples,
        votes,
        report,
        timings,
    })
}

/// Wraps a stage's error with the stage's name.
fn at<E: std::fmt::Display>(stage: &'static str) -> impl FnOnce(E) -> DetectError {
    move |e| DetectError {
        stage,
        message: e.to_string(),
    }
}
