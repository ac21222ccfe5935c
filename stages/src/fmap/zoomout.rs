//! The dense map of a global symmetry: small functional maps fitted to the voted pairs (one
//! per size in `k_init`; the run that keeps the voted pairs and distances best is chosen), then
//! ZoomOut (Melzi, Ren, Rodolà, Sharma, Wonka & Ovsjanikov 2019, Algorithm 1): alternate
//! `T ← NN(Φ_k C, Φ_k)` and `C ← argmin ‖Φ_{k+s} C − Φ_{k+s}[T]‖` while `k` grows. The
//! iterations run on Euclidean farthest-point samples (the paper's fast variant, §4.3); the
//! map is then recovered on every vertex, exactly (blocked products) on meshes up to
//! `exact_max` vertices, else by greedy descent on the mesh graph started from the images of
//! the nearest samples, and refined by dense iterations at the sizes `dense_sizes` whose
//! fitted `C` is projected on the orthogonal matrices (an isometry's functional map is
//! orthogonal, Ovsjanikov et al. 2012, Thm 5.1): on FAUST this lowers the mean ground-truth
//! error from 0.027 to 0.024, on TOSCA from 0.015 to 0.011, at a lower cost than running the
//! samples' iterations on to the same size.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::dense::{refine, Refine};
use super::fit::{apply_rows, fit_rows};
use super::nn::{gather_rows, nearest_rows};
use super::orient::{closer_sense, fit_oriented, Orient, OrientationOps};
use super::orientation::{reversed_fraction, sample_triangles, vertex_normals};
use super::partial::{distortion, probes};
use super::tear::{torn_fraction, TEAR_LENGTH};
use crate::bdm::Embedding;
use crate::eigs::Spectrum;
use crate::geodesic::EdgeGraph;
use crate::mesh::Mesh;

/// ZoomOut parameters (sizes count the constant eigenfunction).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ZoomOutOptions {
    /// Sizes of the map fitted to the voted pairs: each starts a ZoomOut on the samples, and
    /// the run whose map best keeps the voted pairs (biharmonic distance from `T(x)` to `x′`)
    /// and distances (distortion), both over the diameter, is refined on every vertex.
    pub k_init: Vec<usize>,
    /// Relative score gain a larger `k_init` needs to replace a smaller one. 0.25: at 0.125
    /// or less FAUST and SCAPE shapes take a larger start that scores better on the samples
    /// and maps worse (`docs/sensitivity.md` § ZoomOut's start selection).
    pub switch_margin: f64,
    /// Size at which the runs from the `k_init` starts are compared; only the chosen one
    /// goes on to `k_final`, unless its dense map tears (`tear`).
    pub select_at: usize,
    /// Final size (clamped to the spectrum).
    pub k_final: usize,
    /// Growth per iteration. 4 by default, together with `involution` and `commute`
    /// (measured together: `docs/sensitivity.md`): with the dense iterations' priors the
    /// samples' run needs fewer, larger steps, and 2 or 8 do worse on SCAPE or SHREC'07.
    pub step: usize,
    /// Laplacian-commutativity weight of the initial fit.
    pub mu: f64,
    /// Samples the iterations run on (all vertices when the mesh has fewer).
    pub samples: usize,
    /// Largest mesh whose final map is found by exact search.
    pub exact_max: usize,
    /// Sizes of the iterations on every vertex after the samples' run, in order (each clamped
    /// to `k_final ..= spectrum size`): fit `C` to the map, search again. Larger than the
    /// samples' sizes, as the dense fit has rows enough for them.
    pub dense_sizes: Vec<usize>,
    /// Replace each fit of the dense iterations by its nearest orthogonal matrix (an
    /// isometry's `C` is orthogonal in an M-orthonormal basis). Not applied on the samples:
    /// their uniform weights are not the area, and projecting there made FAUST worse.
    pub orthogonal: bool,
    /// With `orthogonal`, project on the orthogonal *involutions* instead (`C = Cᵀ`,
    /// `C² = I`: the map of a reflection is its own inverse). On by default: a reflection's
    /// map is an involution whatever the dataset. Not applied to a map whose samples' map
    /// keeps the orientation (a rotation, see [`KEEPS`]): an octopus' eighth of a turn is no
    /// involution. Alone (step 2, no `commute`) it lowered
    /// the mean error on FAUST (0.0237 → 0.0230), SCAPE (0.0275 → 0.0259), TOSCA high-res
    /// (0.0269 → 0.0262) and TOSCA 5k (0.0105 → 0.0103); with `step` 4 and `commute` 100,
    /// see `docs/sensitivity.md`.
    pub involution: bool,
    /// A selection run whose sample map keeps the orientation (a rotation, not a
    /// reflection; see `orientation.rs`) gives way to the best run that reverses it when
    /// that run's score is at most this multiple of its own (0: off). On SHREC'07 human 12
    /// the best-scoring run was a half turn (left ↔ right and front ↔ back, score 0.032)
    /// and the reflection scored 0.048.
    pub prefer_reflection: f64,
    /// Laplacian-commutativity damping of the dense fits: entry `(i, j)` of each fitted `C`
    /// (size `k`) is divided by `1 + commute·((λ_i − λ_j)/λ_k)²` before the projection (an
    /// isometry's `C` commutes with `Λ`, Ovsjanikov et al. 2012 §5). 0: off. 100 by
    /// default (with `involution` and `step` 4): the damping is relative to `λ_k`, so the
    /// same weight holds on every mesh size and area. 50 and 200 are the table's ×0.5 and
    /// ×2 rows (`docs/sensitivity.md`).
    pub commute: f64,
    /// Weight of the orientation term in the fits of the pairs and of the samples' run
    /// (`orient.rs`, Ren et al. 2018): `‖D̂_f C ± C D̂_f‖²` over heat kernel signatures `f`,
    /// with the sign of the relation the start's plain fit is closer to (a reflection's
    /// anticommutation, a rotation's commutation; a directed seed is a rotation). 0: off.
    /// Scale: at weight 1 a map of the opposite orientation (`C` = I for a reflection's
    /// relation) costs `4k`, the largest misfit of one orthogonal map to another
    /// (`‖Q₁ − Q₂‖²_F ≤ 4k`; the data term is normalized to that scale). 2 by default, the
    /// lowest score of the weights measured (0.5, 1, 2, 4: `docs/sensitivity.md` § Orientation
    /// term): the non-isometric and human datasets gain at every weight of 1 or more, SHREC'07
    /// is where the weight matters.
    pub orient: f64,
    /// When the chosen start's dense map tears more than this fraction of the mesh edges
    /// (`tear.rs`: an edge whose two images lie farther apart than `TEAR_LENGTH` of the
    /// bounding-box diagonal), the other starts are refined too and the map that tears least is
    /// kept, if it tears less than [`TEAR_GAIN`] of the chosen one's (0: off). A continuous
    /// map does not tear; the shapes whose map tore were thin-limbed (a SHREC'07 ant's leg
    /// tips mapped to themselves while the legs went to their mirrors). 0.002: the human
    /// datasets' maps tear at most 0.0009 (FAUST, SCAPE), so they never pay for the extra
    /// runs; 0.001 and 0.004 (×0.5, ×2) keep the same maps (`docs/sensitivity.md` § Tears).
    pub tear: f64,
    /// With `tear`, an alternative start is not refined when its samples' `C` (size
    /// `select_at`) lies within this distance of the chosen start's, as `‖C_alt − C‖_F / √k`
    /// (an orthogonal `C` has entries of size 1/√k: a root-mean-square entry change on that
    /// scale; swapping two basis functions moves it by 2/√k, 0.33 at size 36). Such a start
    /// converges to the same dense map (0: refine every start whose samples' map differs).
    /// 0.1: of the 55 extra refinements on the six datasets, the 23 under 0.1 gave maps that
    /// tore at least 0.86 of the chosen map (0.5 is needed to be taken), and the two
    /// alternatives taken were at 0.27 and 0.43; 0.05 and 0.2 (×0.5, ×2) keep the same maps
    /// (`docs/sensitivity.md` § Tears).
    pub same_start: f64,
}

impl Default for ZoomOutOptions {
    fn default() -> Self {
        Self {
            k_init: vec![8, 12, 16],
            switch_margin: 0.25,
            select_at: 36,
            k_final: 36,
            step: 4,
            mu: 1.0,
            samples: 1500,
            exact_max: 8000,
            dense_sizes: vec![52, 68, 84, 100, 125, 150, 175, 200, 200],
            orthogonal: true,
            involution: true,
            prefer_reflection: 2.0,
            commute: 100.0,
            orient: 2.0,
            tear: 0.002,
            same_start: 0.1,
        }
    }
}

/// A selection run *keeps* the orientation when its sample map reverses fewer than this
/// fraction of the sample triangles, and *reverses* it above [`REVERSES`]. The measure is
/// noisy on thin parts (on a SHREC'07 ant the correct run reversed 0.22 and a wrong one
/// 0.52; on a fish the correct one 0.35), hence the wide margin between the two.
pub(super) const KEEPS: f64 = 0.3;
/// See [`KEEPS`].
const REVERSES: f64 = 0.7;

/// A refined alternative start replaces a torn map (`ZoomOutOptions::tear`) when it tears
/// less than this fraction of that map's edges: half, a clear gain. From 0.25 to 0.6 the same
/// maps are kept on the shared data; at 0.75 two more SHREC'07 maps change, whose ratios (0.66,
/// 0.73) sit within 0.1 of the bound (`docs/sensitivity.md` § Tears).
const TEAR_GAIN: f64 = 0.5;

/// `sizes`, each clamped to `lo..=hi`, without the repeats the clamping makes: a run of
/// equal sizes is kept as one, or two when the list itself ended on a repeated size (one
/// more iteration at the final size). A spectrum of 50 eigenpairs then runs two iterations
/// at 50, not one per listed size.
pub(super) fn clamped_sizes(sizes: &[usize], lo: usize, hi: usize) -> Vec<usize> {
    let mut out: Vec<usize> = sizes.iter().map(|&k| k.clamp(lo, hi.max(lo))).collect();
    let repeat_last = sizes.len() >= 2 && sizes[sizes.len() - 1] == sizes[sizes.len() - 2];
    out.dedup();
    if repeat_last {
        if let Some(&last) = out.last() {
            out.push(last);
        }
    }
    out
}

/// A dense self-map with its functional map.
pub struct DenseMap {
    /// `T(v)` for every vertex, `(n_verts,)`.
    pub map: Vec<u32>,
    /// `C`, `(k, k)` column-major, of the final map.
    pub fmap: Vec<f64>,
    /// Its size.
    pub k: usize,
    /// What was done, for the record.
    pub notes: Vec<String>,
}

/// One ZoomOut run on the samples, with what the selection compares.
pub(super) struct Candidate {
    /// `C` at `k_final`.
    pub c: Vec<f64>,
    /// The samples' images (indices into the samples).
    pub t_s: Vec<u32>,
    /// Mean biharmonic distance / diameter from `T(x)` to the voted partner `x′`.
    violation: f64,
    /// Isometric distortion of the sample map.
    distortion: f64,
    /// The orientation relation its fits kept (`None`: no orientation term).
    pub orient: Option<Orient>,
}

impl Candidate {
    fn score(&self) -> f64 {
        self.violation + self.distortion
    }
}

/// What a seed pair `[x, x′]` says: a reflection's map swaps the two (`T(x) = x′` and
/// `T(x′) = x`, the vote's pairs and a mirror plane's); a rotation's only sends `x` to `x′`
/// (`arms.rs`: its inverse is the turn the other way).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PairSense {
    /// `T(x) = x′` and `T(x′) = x`.
    Swap,
    /// `T(x) = x′` only.
    Directed,
}

/// The seed pairs as rows at size `k0`: `(a, b)`, both `(r, k0)` row-major with
/// `a_v C ≈ b_v`, both ways for [`PairSense::Swap`] (a reflection is an involution), `x ↦ x′`
/// only for [`PairSense::Directed`].
fn pair_rows(
    spec: &Spectrum,
    pairs: &[[u32; 2]],
    sense: PairSense,
    k0: usize,
) -> (Vec<f64>, Vec<f64>) {
    let (n, phi) = (spec.n_verts, &spec.evecs);
    let (src, dst): (Vec<u32>, Vec<u32>) = match sense {
        PairSense::Swap => (
            pairs.iter().flat_map(|p| [p[0], p[1]]).collect(),
            pairs.iter().flat_map(|p| [p[1], p[0]]).collect(),
        ),
        PairSense::Directed => pairs.iter().map(|p| (p[0], p[1])).unzip(),
    };
    (
        gather_rows(phi, n, k0, Some(&src)),
        gather_rows(phi, n, k0, Some(&dst)),
    )
}

/// `C` from row pairs (`fit::fit_rows`), with the orientation term when `orient`
/// (operators, weight, relation) is given and covers size `k`.
#[allow(clippy::too_many_arguments)]
fn fit(
    a: &[f64],
    b: &[f64],
    w: &[f64],
    evals: &[f64],
    k: usize,
    mu: f64,
    orient: Option<(&OrientationOps, f64, Orient)>,
) -> Vec<f64> {
    match orient.filter(|o| k <= o.0.k) {
        Some((ops, weight, o)) => fit_oriented(a, b, w, evals, k, mu, ops, weight, o),
        None => fit_rows(a, b, w, evals, k, mu),
    }
}

/// The size-`k0` map fitted to the seed pairs ([`pair_rows`]), with the orientation term
/// when `orient` (operators, weight, relation) is given.
fn fit_pairs(
    spec: &Spectrum,
    pairs: &[[u32; 2]],
    sense: PairSense,
    k0: usize,
    mu: f64,
    orient: Option<(&OrientationOps, f64, Orient)>,
) -> Vec<f64> {
    let (a, b) = pair_rows(spec, pairs, sense, k0);
    let w = vec![1.0; a.len() / k0];
    fit(&a, &b, &w, &spec.evals[..k0], k0, mu, orient)
}

/// The orientation relation the term enforces on the run from start `k0`: a directed seed
/// is a rotation's ([`Orient::Keeps`]); for a swap (a reflection's pairs, or a half turn's),
/// the relation the plain fit of the pairs at `k0` satisfies better. Each start decides for
/// itself, so the starts can differ, and the selection compares them.
fn start_orientation(
    spec: &Spectrum,
    pairs: &[[u32; 2]],
    sense: PairSense,
    k0: usize,
    mu: f64,
    ops: &OrientationOps,
) -> Orient {
    match sense {
        PairSense::Directed => Orient::Keeps,
        PairSense::Swap => closer_sense(ops, &fit_pairs(spec, pairs, sense, k0, mu, None), k0),
    }
}

/// ZoomOut on `samples` (which hold the pairs' vertices) from `c` of size `k0` up to `k_end`,
/// and the selection criteria of its map.
#[allow(clippy::too_many_arguments)]
pub(super) fn zoomout_on_samples(
    spec: &Spectrum,
    emb: &Embedding,
    samples: &[u32],
    pairs: &[[u32; 2]],
    sense: PairSense,
    mut c: Vec<f64>,
    k0: usize,
    k_end: usize,
    step: usize,
    orient: Option<(&OrientationOps, f64, Orient)>,
) -> Candidate {
    let (n, phi) = (spec.n_verts, &spec.evecs);
    let kf = k_end;
    let ones = vec![1.0; samples.len()];
    let mut k = k0;
    let mut xs = gather_rows(phi, n, k, Some(samples));
    let mut t_s: Vec<u32>;
    loop {
        t_s = nearest_rows(&apply_rows(&xs, &c, k), &xs, k);
        if k >= kf {
            break;
        }
        let k2 = (k + step).min(kf);
        // The samples' rows at the next size serve the fit now and the search next round.
        xs = gather_rows(phi, n, k2, Some(samples));
        let images: Vec<u32> = t_s.iter().map(|&i| samples[i as usize]).collect();
        let b = gather_rows(phi, n, k2, Some(&images));
        c = fit(&xs, &b, &ones, &spec.evals[..k2], k2, 0.0, orient);
        k = k2;
    }
    let image = |v: u32| {
        let i = samples
            .binary_search(&v)
            .expect("pair vertices are samples");
        samples[t_s[i] as usize] as usize
    };
    let (sum, count) = match sense {
        PairSense::Swap => (
            pairs
                .iter()
                .map(|p| {
                    emb.dist(image(p[0]), p[1] as usize) + emb.dist(image(p[1]), p[0] as usize)
                })
                .sum::<f64>(),
            2 * pairs.len(),
        ),
        PairSense::Directed => (
            pairs
                .iter()
                .map(|p| emb.dist(image(p[0]), p[1] as usize))
                .sum::<f64>(),
            pairs.len(),
        ),
    };
    let violation = sum / count.max(1) as f64 / emb.diameter.max(f64::MIN_POSITIVE);
    let probe = probes(samples, 200);
    let probe_img: Vec<u32> = probe.iter().map(|&v| image(v) as u32).collect();
    Candidate {
        c,
        t_s,
        violation,
        distortion: distortion(emb, &probe, &probe_img),
        orient: orient.map(|o| o.2),
    }
}

/// Euclidean farthest-point samples of the vertex positions, from vertex 0.
///
/// Each round updates the distances to the samples and finds the farthest vertex in one
/// pass over blocks of vertices in parallel; the blocks' maxima are combined in order, so the
/// farthest vertex is the first of the largest, as in a sequential pass.
pub fn euclidean_fps(mesh: &Mesh, count: usize) -> Vec<u32> {
    const BLOCK: usize = 4096;
    /// Below this many vertices a round is too short to share (rayon's dispatch per round
    /// would cost more than it saves over the `count` rounds).
    const PARALLEL_FROM: usize = 4 * BLOCK;
    let n = mesh.n_verts();
    let count = count.min(n);
    let mut near = vec![f64::INFINITY; n];
    let mut out = Vec::with_capacity(count);
    let mut v = 0usize;
    // One block's update: the new distances and the block's farthest vertex (first of ties).
    let relax = |p: [f64; 3], b: usize, near: &mut [f64], pos: &[[f64; 3]]| {
        let mut far = (0.0, 0usize);
        for (i, (ni, q)) in near.iter_mut().zip(pos).enumerate() {
            let d = (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2);
            if d < *ni {
                *ni = d;
            }
            if *ni > far.0 {
                far = (*ni, b * BLOCK + i);
            }
        }
        far
    };
    let later_if_larger = |a: (f64, usize), b: (f64, usize)| if b.0 > a.0 { b } else { a };
    for _ in 0..count {
        out.push(v as u32);
        let p = mesh.positions[v];
        let far = if n >= PARALLEL_FROM {
            near.par_chunks_mut(BLOCK)
                .zip(mesh.positions.par_chunks(BLOCK))
                .enumerate()
                .map(|(b, (near, pos))| relax(p, b, near, pos))
                .reduce(|| (0.0, 0usize), later_if_larger)
        } else {
            near.chunks_mut(BLOCK)
                .zip(mesh.positions.chunks(BLOCK))
                .enumerate()
                .map(|(b, (near, pos))| relax(p, b, near, pos))
                .fold((0.0, 0usize), later_if_larger)
        };
        v = far.1;
    }
    out
}

/// The dense map of the symmetry that swaps each `pairs[i][0] ↔ pairs[i][1]`.
/// `mass` `(n_verts,)` weighs the final fit. With `opts.orient > 0` the orientation operators are
/// built here, as the `fmap` stage builds them once per mesh.
pub fn global_map(
    mesh: &Mesh,
    spec: &Spectrum,
    emb: &Embedding,
    mass: &[f64],
    pairs: &[[u32; 2]],
    opts: &ZoomOutOptions,
) -> DenseMap {
    let kf = opts.k_final.max(opts.select_at);
    let ops = (opts.orient > 0.0).then(|| super::orient::orientation_ops(mesh, spec, kf));
    dense_map(
        mesh,
        spec,
        emb,
        mass,
        pairs,
        PairSense::Swap,
        ops.as_ref(),
        opts,
    )
}

/// The dense map seeded by `pairs` read as `sense` says. A [`PairSense::Directed`] seed is a
/// rotation's: no reflection is preferred to it (`prefer_reflection`) and its fits are
/// projected on the orthogonal matrices, never the involutions. `orient` holds the
/// orientation operators at `k_final` or more (`orient.rs`), used when `opts.orient > 0`.
#[allow(clippy::too_many_arguments)]
pub fn dense_map(
    mesh: &Mesh,
    spec: &Spectrum,
    emb: &Embedding,
    mass: &[f64],
    pairs: &[[u32; 2]],
    sense: PairSense,
    orient: Option<&OrientationOps>,
    opts: &ZoomOutOptions,
) -> DenseMap {
    let directed = sense == PairSense::Directed;
    let n = spec.n_verts;
    let kf = opts.k_final.clamp(1, spec.k);
    let step = opts.step.max(1);
    let mut notes = Vec::new();
    // The iterations' samples, with the voted pairs' vertices so the selection below can
    // check them.
    let mut samples: Vec<u32> = if n <= opts.samples {
        (0..n as u32).collect()
    } else {
        euclidean_fps(mesh, opts.samples)
    };
    samples.extend(pairs.iter().flatten());
    samples.sort_unstable();
    samples.dedup();
    let mut starts: Vec<usize> = opts.k_init.iter().map(|&k| k.clamp(1, kf)).collect();
    starts.sort_unstable();
    starts.dedup();
    if starts.is_empty() {
        starts.push(kf.min(8));
    }
    let k_sel = opts.select_at.clamp(1, kf);
    let ops = orient.filter(|o| opts.orient > 0.0 && kf <= o.k);
    let t0 = std::time::Instant::now();
    // The starts are independent runs: in parallel (each result depends on its start only).
    let runs: Vec<Candidate> = starts
        .par_iter()
        .map(|&k0| {
            let term = ops.map(|t| {
                let o = start_orientation(spec, pairs, sense, k0, opts.mu, t);
                (t, opts.orient, o)
            });
            let c0 = fit_pairs(spec, pairs, sense, k0, opts.mu, term);
            zoomout_on_samples(
                spec,
                emb,
                &samples,
                pairs,
                sense,
                c0,
                k0,
                k_sel.max(k0),
                step,
                term,
            )
        })
        .collect();
    // The smallest start is preferred (low-frequency fits are the most robust on humans); a
    // larger one replaces it only when its score is lower by more than `switch_margin`.
    let mut best = 0;
    for (i, r) in runs.iter().enumerate().skip(1) {
        if r.score() < (1.0 - opts.switch_margin) * runs[best].score() {
            best = i;
        }
    }
    // The orientation tests' vertex normals and sample triangles, for a reflection's seeds
    // (a directed seed is a turn: nothing to prefer, no involution to test for).
    let triangles = (!directed).then(|| (vertex_normals(mesh), sample_triangles(mesh, &samples)));
    // The runs' reversed fractions, when a reflection may be preferred.
    let mut reversed: Option<Vec<f64>> = None;
    if let Some((normals, tri)) = triangles
        .as_ref()
        .filter(|_| opts.prefer_reflection > 0.0 && runs.len() > 1)
    {
        let rev: Vec<f64> = runs
            .iter()
            .map(|r| reversed_fraction(mesh, normals, &samples, tri, &r.t_s))
            .collect();
        let reversed = reversed.insert(rev);
        if reversed[best] < KEEPS {
            let alternative = (0..runs.len())
                .filter(|&i| {
                    reversed[i] > REVERSES
                        && runs[i].score() <= opts.prefer_reflection * runs[best].score()
                })
                .min_by(|&i, &j| runs[i].score().total_cmp(&runs[j].score()));
            if let Some(i) = alternative {
                notes.push(format!(
                    "k_init {} keeps the orientation (reverses {:.2} of the sample triangles): \
                     k_init {} reverses {:.2} and is taken instead (prefer_reflection {})",
                    starts[best], reversed[best], starts[i], reversed[i], opts.prefer_reflection
                ));
                tracing::info!(
                    from = starts[best],
                    to = starts[i],
                    "a reflection preferred over an orientation-keeping map"
                );
                best = i;
            }
        }
    }
    notes.push(format!(
        "zoomout k_init {:?} → {k_sel} (selection) → {kf}, step {step}, on {} samples; pair violation + distortion {:?}; chose k_init {}",
        starts,
        samples.len(),
        runs.iter().map(|r| (r.score() * 1e4).round() / 1e4).collect::<Vec<_>>(),
        starts[best]
    ));
    tracing::debug!(
        seconds = t0.elapsed().as_secs_f64(),
        "zoomout selection runs"
    );
    let mut runs: Vec<Option<Candidate>> = runs.into_iter().map(Some).collect();
    let chosen = runs[best].take().expect("one candidate at least");
    let chosen_t_s = chosen.t_s.clone();
    let chosen_c = chosen.c.clone();
    let ctx = Refine {
        mesh,
        spec,
        emb,
        mass,
        samples: &samples,
        triangles: triangles
            .as_ref()
            .map(|(n, t)| (n.as_slice(), t.as_slice())),
        graph: &EdgeGraph::new(mesh),
        pairs,
        sense,
        ops,
        opts,
    };
    let out = refine(&ctx, chosen, k_sel.max(starts[best]), &mut notes);
    let mut out = if opts.tear > 0.0 {
        let others = Others {
            runs,
            starts: &starts,
            chosen: best,
            chosen_t_s: &chosen_t_s,
            chosen_c: &chosen_c,
            reversed: reversed.as_deref(),
            k_sel,
        };
        least_torn(&ctx, out, others, &mut notes)
    } else {
        out
    };
    out.notes = notes;
    out
}

/// The selection runs not refined yet, for [`least_torn`].
struct Others<'a> {
    /// The selection runs; the chosen one's slot is empty.
    runs: Vec<Option<Candidate>>,
    /// Their `k_init` sizes.
    starts: &'a [usize],
    /// Index of the chosen run.
    chosen: usize,
    /// The chosen run's samples' map.
    chosen_t_s: &'a [u32],
    /// The chosen run's `C` (`(k_sel, k_sel)`, column-major).
    chosen_c: &'a [f64],
    /// The runs' reversed fractions of the sample triangles, when measured.
    reversed: Option<&'a [f64]>,
    /// Size at which the runs were compared.
    k_sel: usize,
}

/// `out` (the chosen start's dense map), or the map of another start that tears less than
/// [`TEAR_GAIN`] of it, when `out` tears more than `zoomout.tear` of the edges (`tear.rs`).
/// Each other start whose samples' map differs, and whose `C` moved at least
/// `zoomout.same_start` from the chosen one's, is refined in turn (a reflection's only by
/// starts that reverse the orientation too); the least torn map is kept. What was done is
/// appended to `notes`.
fn least_torn(
    ctx: &Refine<'_>,
    mut out: DenseMap,
    others: Others<'_>,
    notes: &mut Vec<String>,
) -> DenseMap {
    let torn = torn_fraction(ctx.mesh, &out.map, TEAR_LENGTH);
    if torn <= ctx.opts.tear {
        return out;
    }
    let Others {
        runs,
        starts,
        chosen,
        chosen_t_s,
        chosen_c,
        reversed,
        k_sel,
    } = others;
    let mut kept = torn;
    let mut tried = Vec::new();
    for (i, r) in runs.into_iter().enumerate() {
        let Some(r) = r else { continue };
        let reflection_kept = reversed.is_none_or(|k| k[i] > REVERSES || k[chosen] <= REVERSES);
        if r.t_s == chosen_t_s || !reflection_kept {
            continue;
        }
        let moved = c_distance(&r.c, chosen_c);
        if moved < ctx.opts.same_start {
            tried.push(format!(
                "k_init {} not refined: its C moved {moved:.3}",
                starts[i]
            ));
            continue;
        }
        let mut alt_notes = Vec::new();
        let alt = refine(ctx, r, k_sel.max(starts[i]), &mut alt_notes);
        let t = torn_fraction(ctx.mesh, &alt.map, TEAR_LENGTH);
        tried.push(format!(
            "k_init {} (C moved {moved:.3}) refined, tears {t:.4}",
            starts[i]
        ));
        if t < TEAR_GAIN * kept {
            kept = t;
            out = alt;
            notes.push(format!(
                "k_init {} taken instead: its map tears {t:.4}",
                starts[i]
            ));
            notes.extend(alt_notes);
        }
    }
    notes.push(format!(
        "the map tears {torn:.4} of the edges (above tear {}): {}; kept the one that tears {kept:.4}",
        ctx.opts.tear,
        if tried.is_empty() {
            "no other start to refine".to_string()
        } else {
            format!("other starts: {}", tried.join(", "))
        }
    ));
    tracing::info!(torn, kept, "a torn map: other ZoomOut starts refined");
    out
}

/// `‖a − b‖_F / √k` for two `(k, k)` matrices of the same size (any order), or infinity when
/// their sizes differ.
fn c_distance(a: &[f64], b: &[f64]) -> f64 {
    if a.len() != b.len() || a.is_empty() {
        return f64::INFINITY;
    }
    let k = (a.len() as f64).sqrt();
    let ss: f64 = a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum();
    ss.sqrt() / k.sqrt()
}

/// `v` sorted without repeats.
pub(super) fn dedup(mut v: Vec<u32>) -> Vec<u32> {
    v.sort_unstable();
    v.dedup();
    v
}

/// The leading `(k, k)` block of `c` (`(kr, kr)`, column-major).
pub(super) fn leading_block(c: &[f64], kr: usize, k: usize) -> Vec<f64> {
    (0..k)
        .flat_map(|j| c[j * kr..j * kr + k].iter().copied())
        .collect()
}

/// `x` in single precision.
pub(super) fn to_f32(x: &[f64]) -> Vec<f32> {
    x.iter().map(|&v| v as f32).collect()
}

/// Rows `rows` of the row-major `(·, d)` buffer `x`, `(rows.len(), d)` row-major: the
/// row-major counterpart of [`gather_rows`] (contiguous reads, where gathering rows of the
/// column-major `Φ` reads one cache line per entry).
pub(super) fn take_rows(x: &[f64], d: usize, rows: &[u32]) -> Vec<f64> {
    let mut out = vec![0.0; rows.len() * d];
    out.par_chunks_mut(d)
        .zip(rows.par_iter())
        .for_each(|(o, &r)| {
            o.copy_from_slice(&x[r as usize * d..(r as usize + 1) * d]);
        });
    out
}

/// The first `k` columns of the row-major `(·, d)` buffer `x`, row-major.
pub(super) fn leading_cols<T: Copy>(x: &[T], d: usize, k: usize) -> Vec<T> {
    x.chunks(d)
        .flat_map(|row| row[..k].iter().copied())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes::icosphere;

    /// The sequential definition: the first vertex of largest distance to the samples.
    fn fps_sequential(mesh: &Mesh, count: usize) -> Vec<u32> {
        let d2 = |a: [f64; 3], b: [f64; 3]| (0..3).map(|i| (a[i] - b[i]).powi(2)).sum::<f64>();
        let mut near = vec![f64::INFINITY; mesh.n_verts()];
        let mut out = vec![0u32];
        while out.len() < count {
            let p = mesh.positions[*out.last().unwrap() as usize];
            let mut far = (0.0, 0);
            for (i, q) in mesh.positions.iter().enumerate() {
                near[i] = near[i].min(d2(p, *q));
                if near[i] > far.0 {
                    far = (near[i], i);
                }
            }
            out.push(far.1 as u32);
        }
        out
    }

    #[test]
    fn clamped_sizes_drop_the_repeats_clamping_makes() {
        let d = [52, 68, 84, 100, 125, 150, 175, 200, 200];
        assert_eq!(clamped_sizes(&d, 36, 200), d);
        assert_eq!(clamped_sizes(&d, 36, 100), [52, 68, 84, 100, 100]);
        assert_eq!(clamped_sizes(&d, 36, 50), [50, 50]);
        assert_eq!(clamped_sizes(&[40, 60], 36, 50), [40, 50]);
        assert_eq!(clamped_sizes(&[], 36, 50), Vec::<usize>::new());
    }

    #[test]
    fn c_distance_is_the_root_mean_square_entry_change_on_the_scale_of_an_orthogonal_c() {
        let k = 36;
        let eye: Vec<f64> = (0..k * k)
            .map(|i| f64::from(u8::from(i % (k + 1) == 0)))
            .collect();
        let minus: Vec<f64> = eye.iter().map(|x| -x).collect();
        assert_eq!(c_distance(&eye, &eye), 0.0);
        // I and −I, the two orthogonal maps farthest apart: every diagonal entry moves by 2.
        assert!((c_distance(&eye, &minus) - 2.0).abs() < 1e-12);
        // A swap of two basis functions moves four entries by 1: √4 / √k.
        let mut swap = eye.clone();
        swap[0] = 0.0;
        swap[k + 1] = 0.0;
        swap[1] = 1.0;
        swap[k] = 1.0;
        assert!((c_distance(&eye, &swap) - 2.0 / (k as f64).sqrt()).abs() < 1e-12);
        assert_eq!(c_distance(&eye, &eye[..(k - 1) * (k - 1)]), f64::INFINITY);
    }

    #[test]
    fn parallel_farthest_points_equal_the_sequential_definition() {
        // 10,242 vertices (three blocks, the last partial) and 40,962 (parallel rounds); the
        // sphere has many exact ties.
        for level in [5, 6] {
            let mesh = icosphere(level);
            assert_eq!(
                euclidean_fps(&mesh, 200),
                fps_sequential(&mesh, 200),
                "level {level}"
            );
        }
    }
}
