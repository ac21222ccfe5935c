//! The paper's two necessary conditions for pairs `{x, x′}`, `{y, y′}` to share one intrinsic
//! symmetry (§III-F): alike local geometry (`WKS(x) ≈ WKS(x′)`) and preserved distances,
//! `d(x, y) = d(x′, y′)` and `d(x, y′) = d(y, x′)`. The distance criterion is the same for both
//! orientations of either pair, so pairs are unordered.

use serde::{Deserialize, Serialize};

use crate::descriptors::{relative_l1, Descriptor};

/// A candidate pair of samples with alike signatures.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CandidatePair {
    /// Sample indices (into the sample list), `a < b`.
    pub a: u32,
    /// Second sample index.
    pub b: u32,
    /// `relative_l1(WKS(a), WKS(b))`.
    pub descriptor_distance: f64,
    /// Pairs satisfying the distance criterion with this one.
    pub support: u32,
}

/// Tolerances of the two criteria.
#[derive(Clone, Copy, Debug)]
pub struct Criteria {
    /// Absolute tolerance of the distance criterion.
    pub eps: f64,
}

impl Criteria {
    /// The two distance-criterion residuals of pairs `(x, x′)` and `(y, y′)` given the sample
    /// distance matrix `d` (`(m, m)`): `(|d(x,y) − d(x′,y′)|, |d(x,y′) − d(y,x′)|)`.
    pub fn residuals(d: &[f64], m: usize, p: (u32, u32), q: (u32, u32)) -> (f64, f64) {
        let at = |i: u32, j: u32| d[i as usize * m + j as usize];
        (
            (at(p.0, q.0) - at(p.1, q.1)).abs(),
            (at(p.0, q.1) - at(q.0, p.1)).abs(),
        )
    }

    /// Whether `p` and `q` share samples-disjointly a symmetry under the distance criterion.
    pub fn consistent(&self, d: &[f64], m: usize, p: (u32, u32), q: (u32, u32)) -> bool {
        if p.0 == q.0 || p.0 == q.1 || p.1 == q.0 || p.1 == q.1 {
            return false;
        }
        let (e1, e2) = Self::residuals(d, m, p, q);
        e1 < self.eps && e2 < self.eps
    }
}

/// Candidate pairs: for every sample, its `per_sample` nearest other samples in descriptor
/// distance, among those at least `min_separation` away (biharmonic, absolute) and within
/// `threshold × median` of every sample's nearest descriptor distance (scale-free: the
/// relative L1 distance is itself unitless). Returned unordered and deduplicated.
pub fn candidate_pairs(
    desc: &Descriptor,
    samples: &[u32],
    d: &[f64],
    per_sample: usize,
    threshold: f64,
    min_separation: f64,
) -> Vec<CandidatePair> {
    let m = samples.len();
    let (w, cut) = descriptor_weights(desc, samples, d, threshold, min_separation);
    let Some(cut) = cut else {
        return Vec::new();
    };
    let mut out: Vec<CandidatePair> = Vec::new();
    for i in 0..m {
        let mut js: Vec<usize> = (0..m).filter(|&j| w[i * m + j] <= cut).collect();
        js.sort_by(|&a, &b| w[i * m + a].total_cmp(&w[i * m + b]));
        for &j in js.iter().take(per_sample) {
            let (a, b) = (i.min(j) as u32, i.max(j) as u32);
            out.push(CandidatePair {
                a,
                b,
                descriptor_distance: w[i * m + j],
                support: 0,
            });
        }
    }
    out.sort_by_key(|p| (p.a, p.b));
    out.dedup_by_key(|p| (p.a, p.b));
    out
}

/// Fills each pair's support: how many other candidates satisfy the distance criterion with it.
pub fn support(pairs: &mut [CandidatePair], d: &[f64], m: usize, crit: Criteria) {
    let keys: Vec<(u32, u32)> = pairs.iter().map(|p| (p.a, p.b)).collect();
    for (i, p) in pairs.iter_mut().enumerate() {
        p.support = keys
            .iter()
            .enumerate()
            .filter(|&(j, &q)| j != i && crit.consistent(d, m, (p.a, p.b), q))
            .count() as u32;
    }
}

/// Descriptor distances among samples (`(m, m)`, `∞` below `min_separation`) and the cut:
/// `threshold ×` the median of every sample's nearest descriptor distance (`None` when no
/// sample has a partner).
fn descriptor_weights(
    desc: &Descriptor,
    samples: &[u32],
    d: &[f64],
    threshold: f64,
    min_separation: f64,
) -> (Vec<f64>, Option<f64>) {
    let m = samples.len();
    let mut w = vec![f64::INFINITY; m * m];
    for i in 0..m {
        for j in 0..m {
            if i != j && d[i * m + j] >= min_separation {
                w[i * m + j] =
                    relative_l1(desc.row(samples[i] as usize), desc.row(samples[j] as usize));
            }
        }
    }
    let mut nearest: Vec<f64> = (0..m)
        .map(|i| {
            w[i * m..(i + 1) * m]
                .iter()
                .copied()
                .fold(f64::INFINITY, f64::min)
        })
        .filter(|x| x.is_finite())
        .collect();
    if nearest.is_empty() {
        return (w, None);
    }
    nearest.sort_by(f64::total_cmp);
    let cut = threshold * nearest[nearest.len() / 2];
    (w, Some(cut))
}

/// The descriptor cut of [`candidate_pairs`] (absolute), or `∞` when no sample has a partner.
pub(crate) fn descriptor_cut(
    desc: &Descriptor,
    samples: &[u32],
    d: &[f64],
    threshold: f64,
    min_separation: f64,
) -> f64 {
    descriptor_weights(desc, samples, d, threshold, min_separation)
        .1
        .unwrap_or(f64::INFINITY)
}
