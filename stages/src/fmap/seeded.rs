//! Global maps seeded by mirror planes in space (`extrinsic.rs`): on every shape
//! (`FmapOptions::extrinsic_seeds`), or when the vote found no reflection to trust
//! (`FmapOptions::unsure_seeds`).

use super::extrinsic::{mirror_seeds, MirrorSeed};
use super::rotations;
use super::symmetries::{
    agreement, clear_global_distortions, defined_probes, fixed_fraction, near_fixed_fraction,
    whole_distortion, FmapOptions, Origin, Shape, SymmetryKind, SymmetryMap, SAME_MAP,
    SEED_MAX_FIXED,
};
use super::zoomout::PairSense;
use crate::bdm::Embedding;
use crate::characterize::{confidence, LOW_CONFIDENCE as LOW};

/// A seeded map is dropped when its distortion is above this multiple of the best voted
/// global map's (of the best seeded one's when the vote found none), that distortion taken
/// as at least `rotations::DISTORTION_FLOOR` as the group's bound is: a plane that is no
/// mirror of the shape gives a map far from an isometry (0.098 against 0.011 on a SHREC'07
/// fish), while the ground-truth mirror of teddy 162 is 1.13 × the voted maps'. Without the
/// floor, a near-exact voted map (a flat star's flip, 0.0006) dropped the star's true mirrors
/// (0.0040); with it, on the shared data one more map is kept (a second mirror of fish 229,
/// 0.019 beside its mirror's 0.0024), and no symmetry 0 or best map changes.
const MAX_SEED_DISTORTION: f64 = 2.0;

/// The best confidence (`characterize::confidence`) of the voted global maps of `maps`, from
/// their distortion and involution error on 200 probes; 0 when the vote found none. A part
/// identity (more than [`SEED_MAX_FIXED`] of the vertices sent exactly to themselves, the
/// bound `drop_far_globals` measures the others by) gives no trust: staying in place is nearly
/// isometric and its own inverse, so its confidence is high while it moves little of the
/// shape (a held-out TOSCA cat's only voted map besides a poor mirror fixed 0.82 of its
/// vertices, confidence 0.72). Counted exactly fixed, not near fixed, as there: a human's
/// true mirror keeps more than 0.2 of the probes near themselves (TOSCA michael0).
fn voted_trust(emb: &Embedding, maps: &[SymmetryMap]) -> f64 {
    maps.iter()
        .filter(|m| m.kind == SymmetryKind::Global && m.origin == Origin::Vote)
        .filter(|m| fixed_fraction(&m.map) <= SEED_MAX_FIXED)
        .map(|m| {
            let pr = defined_probes(&[&m.map]);
            let back = rotations::return_error(emb, &pr, &m.map, 2).unwrap_or(0.0);
            confidence(whole_distortion(emb, &m.map), back)
        })
        .fold(0.0, f64::max)
}

/// How many mirror planes to seed from when no voted global map of `maps` is a reflection
/// to trust (`FmapOptions::unsure_seeds`): `count`, with a note on each voted global map (or
/// the log alone when there is none), else 0.
pub(super) fn unsure_fallback(emb: &Embedding, maps: &mut [SymmetryMap], count: usize) -> usize {
    if count == 0 {
        return 0;
    }
    let trust = voted_trust(emb, maps);
    if trust >= LOW {
        return 0;
    }
    let note = format!(
        "no voted global map is a reflection to trust (best confidence {trust:.2} < {LOW}): \
         {count} mirror planes in space seed more global maps (unsure_seeds)"
    );
    tracing::info!("{note}");
    // On every voted global map: the characterize stage may drop one as a repeat of another.
    maps.iter_mut()
        .filter(|m| m.kind == SymmetryKind::Global && m.origin == Origin::Vote)
        .for_each(|m| m.notes.push(note.clone()));
    count
}

/// Appends the global maps seeded by the first `count` mirror planes of `mesh` that do not
/// repeat a global map of `maps` (a repeat is noted on the map it repeats).
pub(super) fn add_extrinsic(
    shape: Shape,
    samples: &[u32],
    maps: &mut Vec<SymmetryMap>,
    opts: &FmapOptions,
    count: usize,
) {
    let Shape {
        mesh, emb, mass, ..
    } = shape;
    use rayon::prelude::*;
    let seeds: Vec<MirrorSeed> = mirror_seeds(mesh, mass, samples)
        .into_iter()
        .take(count)
        .collect();
    // Each seed's map, with the note that says where it came from first.
    let found: Vec<SymmetryMap> = seeds
        .into_par_iter()
        .map(|seed| {
            let d = shape.dense(&seed.pairs, PairSense::Swap, &opts.zoomout);
            let what = format!(
                "extrinsic seed: the mirror through the plane of normal ({:.3}, {:.3}, {:.3}) \
                 (residual {:.4} √area)",
                seed.normal[0], seed.normal[1], seed.normal[2], seed.residual
            );
            let mut m = SymmetryMap::global(d, Origin::Extrinsic, seed.pairs, 0);
            m.notes.insert(0, what);
            m
        })
        .collect();
    // The reference distortion: voted global maps that are no near-identity.
    let voted = clear_global_distortions(emb, maps);
    let seeded: Vec<f64> = found
        .iter()
        .map(|m| whole_distortion(emb, &m.map))
        .collect();
    // At least the floor below which two maps are equally isometric, as for the group's
    // members (`rotations::DISTORTION_FLOOR`).
    let reference = voted
        .iter()
        .chain(if voted.is_empty() { &seeded[..] } else { &[] })
        .copied()
        .fold(f64::INFINITY, f64::min)
        .max(rotations::DISTORTION_FLOOR);
    for (m, dist) in found.into_iter().zip(seeded) {
        let what = &m.notes[0];
        let near_fixed = near_fixed_fraction(emb, &m.map);
        if near_fixed > SEED_MAX_FIXED {
            tracing::info!(
                "{what}: {near_fixed:.2} of the probes stay in place (part identity), dropped"
            );
            continue;
        }
        if dist > MAX_SEED_DISTORTION * reference {
            tracing::info!(
                "{what}: distortion {dist:.4} > {MAX_SEED_DISTORTION} × {reference:.4}, dropped"
            );
            continue;
        }
        let repeats = maps.iter().position(|g| {
            g.kind == SymmetryKind::Global && agreement(emb, &g.map, &m.map) >= SAME_MAP
        });
        if let Some(i) = repeats {
            tracing::info!("{what}: repeats global map {i}, dropped");
            let note = format!("{what} gives this map again (dropped)");
            maps[i].notes.push(note);
            continue;
        }
        maps.push(m);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmap::rotations::tests::{global, torus_and_embedding, torus_map, N_MAJOR};

    /// Staying in place is exactly isometric and its own inverse: a voted map that fixes the
    /// shape gives no trust, so the planes seed maps; an exact mirror beside it does.
    #[test]
    fn a_part_identity_gives_no_trust_and_a_mirror_does() {
        let (_, emb) = torus_and_embedding();
        let identity = global(torus_map(|i, j| (i, j)));
        let mirror = global(torus_map(|i, j| (N_MAJOR - i, j)));
        assert!(fixed_fraction(&identity.map) > SEED_MAX_FIXED);
        let mut alone = vec![identity.clone()];
        assert_eq!(unsure_fallback(&emb, &mut alone, 3), 3);
        assert!(
            alone[0]
                .notes
                .iter()
                .any(|n| n.contains("best confidence 0.00")),
            "{:?}",
            alone[0].notes
        );
        let mut both = vec![identity, mirror];
        assert_eq!(unsure_fallback(&emb, &mut both, 3), 0);
        assert!(both.iter().all(|m| m.notes.is_empty()));
        assert_eq!(unsure_fallback(&emb, &mut both[..1], 0), 0, "off");
    }
}
