//! From supported pairs to symmetries: the pairs with enough support are grouped into mutually
//! consistent sets by repeated spectral extraction (the leading eigenvector of the pairwise
//! consistency matrix, Leordeanu & Hebert 2005, as in Xu et al. 2012), then each group after
//! the first is split into spatially connected components: one partial symmetry each.
//! The first (largest) group is the candidate global symmetry. Partial symmetries come, by
//! default, from correspondences grown between extremities (`seeded.rs`); the spectral
//! extraction can go on for them instead (`partial: Spectral`).

use super::candidates::{candidate_pairs, descriptor_cut, support, Criteria};
use super::seeded::{global_candidates, median_spacing, seeded_groups, Seeding};
use super::types::{PartialGrouping, VoteError, VoteGroup, VoteOptions, Votes};
use crate::bdm::Embedding;
use crate::descriptors::Descriptor;
use crate::mesh::UnionFind;

/// Runs correspondence-space voting over `samples`.
///
/// # Errors
/// Inputs of different meshes.
pub fn vote(
    emb: &Embedding,
    desc: &Descriptor,
    samples: &[u32],
    opts: &VoteOptions,
) -> Result<Votes, VoteError> {
    if emb.n_verts != desc.n_verts {
        return Err(VoteError::Mismatch(format!(
            "embedding has {} vertices, descriptor {}",
            emb.n_verts, desc.n_verts
        )));
    }
    if let Some(&v) = samples.iter().find(|&&v| v as usize >= emb.n_verts) {
        return Err(VoteError::Mismatch(format!(
            "sample vertex {v} out of range (n_verts = {})",
            emb.n_verts
        )));
    }
    let m = samples.len();
    let diam = emb.diameter;
    let d = emb.distance_matrix(samples);
    let crit = Criteria {
        eps: opts.eps * diam,
    };
    let mut cands = candidate_pairs(
        desc,
        samples,
        &d,
        opts.per_sample,
        opts.descriptor_threshold,
        opts.min_separation * diam,
    );
    support(&mut cands, &d, m, crit);
    let best = cands.iter().map(|p| p.support).max().unwrap_or(0);
    let floor = ((opts.min_support * best as f64).ceil() as u32).max(2);
    let kept: Vec<(u32, u32)> = cands
        .iter()
        .filter(|p| p.support >= floor)
        .map(|p| (p.a, p.b))
        .collect();
    let supp: std::collections::HashMap<(u32, u32), u32> =
        cands.iter().map(|p| ((p.a, p.b), p.support)).collect();
    let mut groups = Vec::new();
    let mut alive: Vec<bool> = vec![true; kept.len()];
    let seeded = opts.partial == PartialGrouping::Seeded;
    while groups.len() < opts.max_symmetries && (!seeded || groups.is_empty()) {
        let idx: Vec<usize> = (0..kept.len()).filter(|&i| alive[i]).collect();
        if idx.len() < opts.min_pairs {
            break;
        }
        let members = extract(&kept, &idx, &d, m, crit, opts.consistency);
        for &i in &members {
            alive[i] = false;
        }
        if members.len() < opts.min_pairs {
            // The strongest remaining cluster is too small: drop its seed and go on.
            if members.is_empty() {
                break;
            }
            continue;
        }
        let pairs: Vec<(u32, u32)> = members.iter().map(|&i| kept[i]).collect();
        let first = groups.is_empty();
        let parts = if first {
            vec![pairs]
        } else {
            components(&pairs, &d, m, opts.link_radius * diam)
        };
        for part in parts.into_iter().filter(|p| p.len() >= opts.min_pairs) {
            groups.push(group_of(&part, first, &supp, samples));
        }
    }
    if seeded && !groups.is_empty() && opts.second_global > 0.0 {
        groups.extend(further_globals(
            &kept, &mut alive, &d, m, crit, opts, &supp, samples,
        ));
    }
    if seeded && !groups.is_empty() {
        let cut = descriptor_cut(
            desc,
            samples,
            &d,
            opts.descriptor_threshold,
            opts.min_separation * diam,
        );
        let seeding = Seeding {
            d: &d,
            samples,
            desc,
            eps: crit.eps,
            cut: opts.partial_descriptor_factor * cut,
            min_separation: opts.min_separation * diam,
            consistency: opts.consistency,
            reach: opts.reach * median_spacing(&d, m),
        };
        let global = groups[0].clone();
        let (partial, parts) = seeded_groups(&seeding, &global, opts, diam);
        groups.extend(global_candidates(
            &seeding,
            &global,
            partial,
            opts.merge_global,
            opts.max_global_candidates,
        ));
        groups.extend(parts);
    }
    let first = usize::from(!groups.is_empty());
    groups[first..].sort_by_key(|g| std::cmp::Reverse(g.support));
    groups.truncate(opts.max_symmetries);
    Ok(Votes {
        samples: samples.to_vec(),
        candidates: cands,
        groups,
        eps: crit.eps,
        diameter: diam,
    })
}

/// Further global reflections among the pairs the first group left (`alive`): spectral
/// extractions, each kept when it holds at least `second_global` times the first group's
/// pairs and most of its pairs disagree with the first group (else it is the first
/// symmetry again, from the samples' other pairings). At most `max_global_candidates`, from
/// at most twice as many extractions.
#[allow(clippy::too_many_arguments)]
fn further_globals(
    kept: &[(u32, u32)],
    alive: &mut [bool],
    d: &[f64],
    m: usize,
    crit: Criteria,
    opts: &VoteOptions,
    supp: &std::collections::HashMap<(u32, u32), u32>,
    samples: &[u32],
) -> Vec<VoteGroup> {
    let first: Vec<(u32, u32)> = (0..kept.len())
        .filter(|&i| !alive[i])
        .map(|i| kept[i])
        .collect();
    let need = (opts.second_global * first.len() as f64).max(opts.min_pairs as f64);
    let mut out = Vec::new();
    for _ in 0..2 * opts.max_global_candidates {
        if out.len() >= opts.max_global_candidates {
            break;
        }
        let idx: Vec<usize> = (0..kept.len()).filter(|&i| alive[i]).collect();
        if (idx.len() as f64) < need {
            break;
        }
        let members = extract(kept, &idx, d, m, crit, opts.consistency);
        if members.is_empty() {
            break;
        }
        for &i in &members {
            alive[i] = false;
        }
        if (members.len() as f64) < need {
            break;
        }
        let pairs: Vec<(u32, u32)> = members.iter().map(|&i| kept[i]).collect();
        let same = pairs
            .iter()
            .filter(|&&p| {
                let n = first
                    .iter()
                    .filter(|&&q| crit.consistent(d, m, p, q))
                    .count();
                2 * n >= first.len()
            })
            .count();
        if 2 * same >= pairs.len() {
            continue;
        }
        tracing::debug!(
            pairs = pairs.len(),
            first = first.len(),
            "a further global group"
        );
        out.push(group_of(&pairs, true, supp, samples));
    }
    out
}

/// The group of sample-index `pairs`, as vertex pairs, with their summed support.
fn group_of(
    pairs: &[(u32, u32)],
    global: bool,
    supp: &std::collections::HashMap<(u32, u32), u32>,
    samples: &[u32],
) -> VoteGroup {
    VoteGroup {
        global,
        support: pairs.iter().map(|p| supp[p]).sum(),
        pairs: pairs
            .iter()
            .map(|&(a, b)| [samples[a as usize], samples[b as usize]])
            .collect(),
    }
}

/// One mutually consistent, sample-disjoint set among `idx` by spectral extraction.
fn extract(
    pairs: &[(u32, u32)],
    idx: &[usize],
    d: &[f64],
    m: usize,
    crit: Criteria,
    consistency: f64,
) -> Vec<usize> {
    let p = idx.len();
    let sigma2 = (crit.eps * 0.5).powi(2);
    let mut a = vec![0.0; p * p];
    for i in 0..p {
        for j in 0..p {
            let (pi, pj) = (pairs[idx[i]], pairs[idx[j]]);
            if i != j && crit.consistent(d, m, pi, pj) {
                let (e1, e2) = Criteria::residuals(d, m, pi, pj);
                a[i * p + j] = (-(e1 * e1 + e2 * e2) / (2.0 * sigma2)).exp();
            }
        }
    }
    // Power iteration from the uniform vector (A ≥ 0: Perron vector).
    let mut x = vec![1.0 / (p as f64).sqrt(); p];
    for _ in 0..200 {
        let mut y: Vec<f64> = (0..p)
            .map(|i| {
                a[i * p..(i + 1) * p]
                    .iter()
                    .zip(&x)
                    .map(|(u, v)| u * v)
                    .sum::<f64>()
                    + 1e-3 * x[i]
            })
            .collect();
        let nrm = y.iter().map(|v| v * v).sum::<f64>().sqrt();
        if !(nrm > 0.0) {
            break;
        }
        y.iter_mut().for_each(|v| *v /= nrm);
        let delta: f64 = y.iter().zip(&x).map(|(u, v)| (u - v).abs()).sum();
        x = y;
        if delta < 1e-10 {
            break;
        }
    }
    let mut order: Vec<usize> = (0..p).collect();
    order.sort_by(|&i, &j| x[j].total_cmp(&x[i]).then(i.cmp(&j)));
    let mut group: Vec<usize> = Vec::new();
    let mut used = std::collections::HashSet::new();
    for &i in &order {
        if x[i] <= 1e-9 * x[order[0]] && !group.is_empty() {
            break;
        }
        let pi = pairs[idx[i]];
        if used.contains(&pi.0) || used.contains(&pi.1) {
            continue;
        }
        let ok = group.iter().filter(|&&g| a[i * p + g] > 0.0).count();
        if group.is_empty() || ok as f64 >= consistency * group.len() as f64 {
            used.insert(pi.0);
            used.insert(pi.1);
            group.push(i);
        }
    }
    // Prune until every member agrees with `consistency` of the others (the greedy pass only
    // checked the members present when each joined).
    loop {
        let agree: Vec<usize> = group
            .iter()
            .map(|&i| {
                group
                    .iter()
                    .filter(|&&g| g != i && a[i * p + g] > 0.0)
                    .count()
            })
            .collect();
        let need = consistency * (group.len().saturating_sub(1)) as f64;
        let Some((worst, _)) = agree
            .iter()
            .enumerate()
            .filter(|&(_, &c)| (c as f64) < need)
            .min_by_key(|&(_, &c)| c)
        else {
            break;
        };
        group.remove(worst);
    }
    group.into_iter().map(|i| idx[i]).collect()
}

/// Splits pairs into components: `p`, `q` linked when both ends are within `radius` (either
/// orientation).
fn components(pairs: &[(u32, u32)], d: &[f64], m: usize, radius: f64) -> Vec<Vec<(u32, u32)>> {
    let at = |i: u32, j: u32| d[i as usize * m + j as usize];
    let mut uf = UnionFind::new(pairs.len());
    for i in 0..pairs.len() {
        for j in i + 1..pairs.len() {
            let (p, q) = (pairs[i], pairs[j]);
            let direct = at(p.0, q.0).max(at(p.1, q.1));
            let crossed = at(p.0, q.1).max(at(p.1, q.0));
            if direct.min(crossed) < radius {
                uf.union(i as u32, j as u32);
            }
        }
    }
    let mut by_root: std::collections::BTreeMap<u32, Vec<(u32, u32)>> = Default::default();
    for (i, &p) in pairs.iter().enumerate() {
        by_root.entry(uf.find(i as u32)).or_default().push(p);
    }
    let mut out: Vec<_> = by_root.into_values().collect();
    out.sort_by_key(|c| std::cmp::Reverse(c.len()));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Euclidean distances among `points`, `(m, m)`.
    fn distances(points: &[[f64; 2]]) -> Vec<f64> {
        let m = points.len();
        let mut d = vec![0.0; m * m];
        for i in 0..m {
            for j in 0..m {
                d[i * m + j] = ((points[i][0] - points[j][0]).powi(2)
                    + (points[i][1] - points[j][1]).powi(2))
                .sqrt();
            }
        }
        d
    }

    /// Generic points of the quadrant `x, y > 0`.
    const QUADRANT: [[f64; 2]; 5] = [[0.3, 0.9], [0.7, 0.2], [1.1, 0.6], [0.5, 1.4], [1.6, 1.1]];

    /// The first extraction over `pairs`, then `further_globals` over what it left.
    fn first_and_further(
        points: &[[f64; 2]],
        pairs: &[(u32, u32)],
        second_global: f64,
    ) -> (Vec<(u32, u32)>, Vec<VoteGroup>) {
        let (d, m) = (distances(points), points.len());
        let crit = Criteria { eps: 0.05 };
        let opts = VoteOptions {
            second_global,
            ..VoteOptions::default()
        };
        let all: Vec<usize> = (0..pairs.len()).collect();
        let first = extract(pairs, &all, &d, m, crit, opts.consistency);
        let mut alive = vec![true; pairs.len()];
        first.iter().for_each(|&i| alive[i] = false);
        let supp = pairs.iter().map(|&p| (p, 1)).collect();
        let samples: Vec<u32> = (0..m as u32).collect();
        let further = further_globals(pairs, &mut alive, &d, m, crit, &opts, &supp, &samples);
        (first.iter().map(|&i| pairs[i]).collect(), further)
    }

    #[test]
    fn the_second_mirror_of_a_shape_with_two_becomes_a_further_global_group() {
        // The quadrant's points and their images under x ↦ −x (R1) and y ↦ −y (R2): point
        // 4q + j, with bit 0 of j the sign of x and bit 1 that of y.
        let points: Vec<[f64; 2]> = QUADRANT
            .iter()
            .flat_map(|&[x, y]| [[x, y], [-x, y], [x, -y], [-x, -y]])
            .collect();
        let mirror = |bit: u32| -> Vec<(u32, u32)> {
            (0..points.len() as u32)
                .filter(|v| v & bit == 0)
                .map(|v| (v, v | bit))
                .collect()
        };
        let pairs: Vec<(u32, u32)> = mirror(1).into_iter().chain(mirror(2)).collect();
        let (first, further) = first_and_further(&points, &pairs, 0.3);
        assert_eq!(first.len(), 10, "one mirror's ten pairs");
        let bit = first[0].0 ^ first[0].1;
        assert!(first.iter().all(|p| p.0 ^ p.1 == bit), "{first:?}");
        assert_eq!(further.len(), 1, "{further:?}");
        assert!(further[0].global);
        let other = 3 - bit;
        assert_eq!(further[0].pairs.len(), 10);
        assert!(
            further[0].pairs.iter().all(|p| p[0] ^ p[1] == other),
            "{:?}",
            further[0].pairs
        );
        // Ten pairs are fewer than 1.1 times the first group's ten: no further group.
        assert!(first_and_further(&points, &pairs, 1.1).1.is_empty());
    }

    #[test]
    fn the_first_mirror_paired_again_through_near_samples_is_no_further_group() {
        // Points, their mirror images, and a second sample near each image: the pairs with
        // the near samples are the first symmetry again.
        let mut points: Vec<[f64; 2]> = QUADRANT.to_vec();
        points.extend(QUADRANT.iter().map(|&[x, y]| [-x, y]));
        points.extend(QUADRANT.iter().map(|&[x, y]| [-x + 0.002, y + 0.001]));
        let pairs: Vec<(u32, u32)> = (0..5u32).flat_map(|q| [(q, q + 5), (q, q + 10)]).collect();
        let (first, further) = first_and_further(&points, &pairs, 0.3);
        assert_eq!(first.len(), 5);
        assert!(further.is_empty(), "{further:?}");
    }
}
