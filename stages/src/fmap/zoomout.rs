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

use super::fit::{apply_rows, fit_rows};
use super::nn::{gather_rows, nearest_rows};
use super::orient::{closer_sense, fit_oriented, Orient, OrientationOps};
use super::partial::{distortion, probes};
use crate::bdm::Embedding;
use crate::eigs::Spectrum;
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
    /// and the reflection scored 0.048. With the orientation term (`orient`), a start of a
    /// swap seed whose pairs' fit is closer to a turn's relation is also run under the
    /// mirror's, so that a reflection is there to prefer (SCAPE's held-out mesh014 was a
    /// half turn on every start); 0 turns both off.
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
    /// With `tear`, a refined alternative start that tears less than the kept map (but not
    /// less than [`TEAR_GAIN`] of it) is also taken when its isometric distortion (biharmonic,
    /// on 200 probe vertices: `symmetries::whole_distortion`) is below this multiple of the
    /// kept map's: better on both counts symflow measures without ground truth (0: off). 0.9,
    /// a 10 % margin, the value with the fewest held-out failures of those measured (0.8, 0.9,
    /// 0.95, 0.975, 1: `docs/sensitivity.md` § Tears, the distortion too). Without a margin,
    /// alternatives within 1 % of the kept map's distortion swapped maps of the same quality
    /// both ways (a held-out SCAPE pose then failed on one pair); at 0.8 a bust that passes at
    /// 0.9 fails again.
    pub tear_distortion: f64,
    /// When a refined reflection of a genus-0 mesh leaves more than this fraction of its
    /// probes on their own side of its fixed curve (a limb flipped onto itself,
    /// `characterize/own_side.rs`), starts with one low mode's sign flipped are refined too
    /// (`flip.rs`; 0: off). 0.4: above the 0.34 that correct reflections leave at most on the
    /// shared data, below the 0.43–0.80 of the held-out maps it mends; at 0.2 (×0.5) two
    /// correct held-out TOSCA maps are replaced by wrong ones, at 0.8 (×2) none is mended
    /// (`docs/sensitivity.md` § Flipped limbs).
    pub flip_own_side: f64,
    /// With `flip_own_side`, a flipped start's map is taken only when its isometric distortion
    /// (biharmonic, 200 probes) is at most this multiple of the kept map's. 3: the factor
    /// within which symmetry 0's rule calls two maps about as isometric
    /// (`characterize.near_distortion`), so a mended map is one the rule would still weigh
    /// against the kept one. A limb flipped onto itself is torn where it meets the body, yet
    /// its own side is isometric, so the kept map can be the less distorted; at 1.5 and 0.75
    /// fewer held-out shapes are mended (`docs/sensitivity.md` § Flipped limbs).
    pub flip_distortion: f64,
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
            tear_distortion: 0.9,
            flip_own_side: 0.4,
            flip_distortion: 3.0,
        }
    }
}

/// A selection run *keeps* the orientation when its sample map reverses fewer than this
/// fraction of the sample triangles, and *reverses* it above [`REVERSES`]. The measure is
/// noisy on thin parts (on a SHREC'07 ant the correct run reversed 0.22 and a wrong one
/// 0.52; on a fish the correct one 0.35), hence the wide margin between the two.
/// Sensitivity: `docs/sensitivity.md` § Constants of the fmap stage.
pub(super) const KEEPS: f64 = 0.3;
/// See [`KEEPS`].
pub(super) const REVERSES: f64 = 0.7;

/// A refined alternative start replaces a torn map (`ZoomOutOptions::tear`) when it tears
/// less than this fraction of that map's edges: half, a clear gain. From 0.25 to 0.6 the same
/// maps are kept on the shared data; at 0.75 two more SHREC'07 maps change, whose ratios (0.66,
/// 0.73) sit within 0.1 of the bound (`docs/sensitivity.md` § Tears).
pub(super) const TEAR_GAIN: f64 = 0.5;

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
    /// `C` at `k_final`: `(k, k)`, column-major.
    pub c: Vec<f64>,
    /// The size of `c`.
    pub k: usize,
    /// The samples' images (indices into the samples).
    pub t_s: Vec<u32>,
    /// Mean biharmonic distance / diameter from `T(x)` to the voted partner `x′`.
    pub violation: f64,
    /// Isometric distortion of the sample map.
    pub distortion: f64,
    /// The orientation relation its fits kept (`None`: no orientation term).
    pub orient: Option<Orient>,
}

impl Candidate {
    /// What the selection compares: pair violation plus distortion.
    pub fn score(&self) -> f64 {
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
pub(super) fn fit_pairs(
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
pub(super) fn start_orientation(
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
        k,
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

/// `v` sorted without repeats.
pub(super) fn dedup(mut v: Vec<u32>) -> Vec<u32> {
    v.sort_unstable();
    v.dedup();
    v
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
