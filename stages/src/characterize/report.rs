//! The `characterize` stage's numerics: scores, clusters, distortion and coverage, and the
//! final ordering (id 0 is the main global symmetry).

use serde::{Deserialize, Serialize};

use super::own_side::{measure_own_side, scale_by_own_side};
use super::{cluster_1d, offdiag_score, order_symmetries, set_confidence};
use crate::bdm::Embedding;
use crate::fmap::{
    agreement, distortion, probes, return_error, vertex_areas, Origin, Symmetries, SymmetryKind,
    SAME_MAP,
};
use crate::mesh::Mesh;

/// Parameters of `characterize`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CharacterizeOptions {
    /// Single-linkage cut in the symmetry space.
    pub cluster_gap: f64,
    /// Region vertices (evenly spaced) whose pairwise distances measure distortion.
    pub distortion_probes: usize,
    /// A vertex is (nearly) fixed when its image is within this fraction of the biharmonic
    /// diameter of it.
    pub fixed_radius: f64,
    /// A global map fixing more than this area fraction is not a reflection of the whole
    /// shape (a reflection fixes a thin band along its plane; a map that fell into the
    /// identity on some limbs fixes those limbs): it is ordered after the global maps that
    /// fix less, whatever its distortion.
    pub max_fixed: f64,
    /// Global maps within this multiple of the least distortion of those tied with them
    /// come first, then the most involutive of them (`choice.rs`, branches 5–7). 3: the
    /// mirror a person names is not always the most isometric reflection; a seated teddy's
    /// left ↔ right mirror is 1.5–2.6 × as distorted as its front ↔ back flip (SHREC'07
    /// teddies held out of the shared data: 163, 170, 178), and 3 holds them with a margin.
    /// 3–8 give the same symmetry 0 on every shared and held-out shape; 2 fails teddy 178.
    /// Sensitivity: `docs/sensitivity.md` § Symmetry 0 and § Held-out shapes.
    pub near_distortion: f64,
    /// A global map whose images agree with those of a global map ranked before it on at
    /// least this fraction of the probes (within 5 % of the diameter) is a repeat: dropped,
    /// and noted on the map it repeats. Two vote groups often refine to one map (SHREC'07
    /// table 143: one mirror three times). 0.8: the agreement at which the fmap stage calls
    /// a seeded map or a composition a repeat (`fmap::SAME_MAP`). 0 keeps every map (the
    /// check is off); sensitivity: `docs/sensitivity.md` § Repeats.
    pub repeat_agreement: f64,
    /// Symmetry 0's confidence is multiplied by `min(1, margin / confidence_margin)`, its
    /// margin the error of its rival (the next map the rule told apart from it by
    /// distortion and closure) over its own (`confidence.rs`). 2: a rival as good halves the
    /// confidence, one at least twice as bad leaves it, so an exact map is warned on when
    /// its rival is as good as it. 0: off. Sensitivity:
    /// `docs/sensitivity.md` § Confidence, the margin.
    pub confidence_margin: f64,
    /// Symmetry 0's confidence, when it is a reflection of a genus-0 mesh, is multiplied by
    /// `1 − own_side`, the fraction of this many probes that it leaves on their own side of
    /// its fixed curve (`own_side.rs`: a limb flipped onto itself). 100: the probes of
    /// `experiments/own_side.py`, whose measure this is. 0: off.
    pub own_side_probes: usize,
    /// A probe is at least this far (`√area`) from the fixed curve. 0.1: away from the band
    /// along the plane where a correct map's fixed set is ragged; on the held-out shapes it
    /// warns on more failures than 0.05 and on no more passes, 0.2 on more of both
    /// (`docs/sensitivity.md` § Confidence, own side).
    pub own_side_far: f64,
    /// Pieces of fixed vertices within this (`√area`) of the largest are joined to it. 0.06:
    /// closes the gaps a correct map leaves along its midline; sensitivity:
    /// `docs/sensitivity.md` § Confidence, own side.
    pub own_side_merge: f64,
    /// A reflection that leaves more than this fraction of its probes on their own side of
    /// its fixed curve is no mirror of the whole shape: among the global maps about as
    /// isometric (`choice.rs`, branch 6) it comes after those that leave fewer. 0.75: three
    /// quarters of the shape not taken across, where a mirror takes every part. No correct
    /// reflection of the shared data leaves more than 0.34 (FAUST tr_reg_055), 3 of 367 on
    /// the held-out shapes do. 0.5 and 0.25 mend the same held-out shape and make failing
    /// ones worse (a hand 0.41 → 0.56); 1: off. Sensitivity: `docs/sensitivity.md` § Across
    /// the fixed curve.
    pub max_own_side: f64,
}

impl Default for CharacterizeOptions {
    fn default() -> Self {
        Self {
            cluster_gap: 0.05,
            distortion_probes: 200,
            fixed_radius: 0.01,
            max_fixed: 0.2,
            near_distortion: 3.0,
            repeat_agreement: SAME_MAP,
            confidence_margin: 2.0,
            own_side_probes: 100,
            own_side_far: 0.1,
            own_side_merge: 0.06,
            max_own_side: 0.75,
        }
    }
}

/// One characterized symmetry.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CharacterizedSymmetry {
    /// Position in the report.
    pub id: usize,
    /// Global or partial.
    pub kind: SymmetryKind,
    /// Voted, or seeded by a mirror plane.
    pub origin: Origin,
    /// Voting support.
    pub support: u32,
    /// Area fraction of the region where the map is defined.
    pub coverage: f64,
    /// Mean `|d(a,b) − d(Ta,Tb)| / diameter` over pairs of probe vertices of the region
    /// (biharmonic distance, the paper's intrinsic distance).
    pub distortion: f64,
    /// Area fraction of the shape whose image is within `fixed_radius` of itself.
    pub fixed: f64,
    /// Fraction of probe triangles whose orientation the map reverses: about 1 for a
    /// reflection, about 0 for a rotation (`fmap::reversed_area_fraction`).
    pub reversed: f64,
    /// A global map that keeps the orientation: its order as a rotation.
    pub order: Option<u32>,
    /// Involution error `‖T∘T − id‖`: mean biharmonic distance from a probe vertex (where
    /// `T∘T` is defined) to its image under `T∘T`, over the diameter. About 0 for a
    /// reflection, large for a rotation of order above 2.
    pub involution_error: f64,
    /// How far the map carries the shape, `‖T − id‖`: mean biharmonic distance from a probe
    /// vertex to its image, over the diameter. A mirror that swaps the sides (a teddy's
    /// arms, legs and ears) moves the shape farther than one that folds each limb onto
    /// itself (its front ↔ back flip). Reported for the reader; the rule of `choice.rs`
    /// does not use it (`docs/sensitivity.md` § Held-out shapes says why).
    pub displacement: f64,
    /// `‖Tⁿ − id‖` with `n` the order (2 for a reflection or a partial map: the involution
    /// error), measured as `involution_error`.
    pub closure_error: f64,
    /// Off-diagonality `⟨W, |C|⟩ / Σ|C|`, the point in the symmetry space.
    pub offdiag_score: f64,
    /// How far the map can be trusted without ground truth, in [0, 1] (`confidence.rs`);
    /// symmetry 0's also counts its `margin`.
    pub confidence: f64,
    /// Symmetry 0 only: its rival's `distortion + closure_error` over its own, the rival
    /// being the next map the rule told apart from it by those two alone (`confidence.rs`);
    /// `None` on the others and when symmetry 0 had no rival.
    pub margin: Option<f64>,
    /// A reflection of a genus-0 mesh: the fraction of probes it leaves on their own side of
    /// its fixed curve (`own_side.rs`); `None` on other maps and meshes.
    pub own_side: Option<f64>,
    /// Cluster in the symmetry space.
    pub cluster: usize,
    /// Voted vertex pairs.
    pub pairs: Vec<[u32; 2]>,
    /// Size of `C`.
    pub k: usize,
    /// `C`, `(k, k)` column-major.
    pub fmap: Vec<f64>,
    /// `T(v)` or −1, `(n_verts,)`.
    pub map: Vec<i32>,
    /// How it was made.
    pub notes: Vec<String>,
}

/// Everything found on one mesh.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SymmetryReport {
    /// Vertices of the mesh the stages saw (after cleaning).
    pub n_vertices: usize,
    /// Vertices of the source file, before cleaning.
    pub source_vertices: usize,
    /// `kept_vertices[v]` is the source index of vertex `v` (`(n_vertices,)`); empty when
    /// cleaning kept every vertex in order, so that the two numberings agree.
    pub kept_vertices: Vec<u32>,
    /// Biharmonic diameter used to normalize distortion.
    pub diameter: f64,
    /// Symmetries in the order of `choice.rs` (symmetry 0 first).
    pub symmetries: Vec<CharacterizedSymmetry>,
}

/// Characterizes every symmetry of `syms`.
pub fn characterize(
    mesh: &Mesh,
    emb: &Embedding,
    syms: &Symmetries,
    opts: &CharacterizeOptions,
) -> SymmetryReport {
    let area = vertex_areas(mesh);
    let mut out: Vec<CharacterizedSymmetry> = syms
        .maps
        .iter()
        .map(|s| {
            let region: Vec<u32> = (0..s.map.len() as u32)
                .filter(|&v| s.map[v as usize] >= 0)
                .collect();
            let probes = probes(&region, opts.distortion_probes);
            let images: Vec<u32> = probes.iter().map(|&v| s.map[v as usize] as u32).collect();
            CharacterizedSymmetry {
                id: 0,
                kind: s.kind,
                origin: s.origin,
                support: s.support,
                coverage: region.iter().map(|&v| area[v as usize]).sum(),
                distortion: distortion(emb, &probes, &images),
                fixed: region
                    .iter()
                    .filter(|&&v| {
                        emb.dist(v as usize, s.map[v as usize] as usize)
                            < opts.fixed_radius * emb.diameter
                    })
                    .map(|&v| area[v as usize])
                    .sum(),
                reversed: s.reversed,
                order: s.order,
                displacement: return_error(emb, &probes, &s.map, 1).unwrap_or(0.0),
                involution_error: return_error(emb, &probes, &s.map, 2).unwrap_or(0.0),
                closure_error: return_error(emb, &probes, &s.map, s.order.unwrap_or(2))
                    .unwrap_or(0.0),
                offdiag_score: offdiag_score(&s.fmap, s.k),
                confidence: 0.0,
                margin: None,
                own_side: None,
                cluster: 0,
                pairs: s.pairs.clone(),
                k: s.k,
                fmap: s.fmap.clone(),
                map: s.map.clone(),
                notes: s.notes.clone(),
            }
        })
        .collect();
    // Symmetry 0 and the order after it: `choice.rs`, which reads each reflection's own side.
    let unmeasured = measure_own_side(mesh, &mut out, opts);
    order_symmetries(&mut out, opts);
    drop_repeats(emb, &mut out, opts.repeat_agreement);
    set_confidence(&mut out, opts);
    scale_by_own_side(&mut out, opts, unmeasured.as_deref());
    let scores: Vec<f64> = out.iter().map(|s| s.offdiag_score).collect();
    let clusters = cluster_1d(&scores, opts.cluster_gap);
    for (i, s) in out.iter_mut().enumerate() {
        s.id = i;
        s.cluster = clusters[i];
    }
    SymmetryReport {
        n_vertices: mesh.n_verts(),
        source_vertices: mesh.n_verts(),
        kept_vertices: Vec::new(),
        diameter: emb.diameter,
        symmetries: out,
    }
}

/// Drops every global symmetry of `syms` (in their final order) whose map agrees with that
/// of a global symmetry before it on at least `threshold` of the probes
/// (`fmap::agreement`); each drop is noted on the map kept. The order of the rest, and so
/// symmetry 0, is unchanged. `threshold` 0 drops nothing.
fn drop_repeats(emb: &Embedding, syms: &mut Vec<CharacterizedSymmetry>, threshold: f64) {
    if !(threshold > 0.0) {
        return;
    }
    let mut kept: Vec<CharacterizedSymmetry> = Vec::with_capacity(syms.len());
    for s in syms.drain(..) {
        let twin = (s.kind == SymmetryKind::Global)
            .then(|| {
                kept.iter()
                    .enumerate()
                    .filter(|(_, k)| k.kind == SymmetryKind::Global)
                    .map(|(i, k)| (i, agreement(emb, &k.map, &s.map)))
                    .find(|&(_, a)| a >= threshold)
            })
            .flatten();
        match twin {
            Some((i, a)) => {
                let note = format!(
                    "a repeat of this map dropped: {:?} map, support {}, distortion {:.4}, \
                     images agreeing on {:.0} % of the probes (repeat_agreement {threshold})",
                    s.origin,
                    s.support,
                    s.distortion,
                    100.0 * a
                );
                tracing::info!("{note}");
                kept[i].notes.push(note);
            }
            None => kept.push(s),
        }
    }
    *syms = kept;
}

impl SymmetryReport {
    /// Records the cleaning's renumbering (`kept[v]` = source index of vertex `v`) so that
    /// maps and pairs can be given in the source file's numbering.
    pub fn set_source_numbering(&mut self, source_vertices: usize, kept: &[u32]) {
        let identity = source_vertices == self.n_vertices
            && kept.iter().enumerate().all(|(i, &k)| k as usize == i);
        self.source_vertices = source_vertices;
        self.kept_vertices = if identity { Vec::new() } else { kept.to_vec() };
    }

    /// Source index of processed vertex `v`.
    pub fn source_index(&self, v: u32) -> u32 {
        self.kept_vertices.get(v as usize).copied().unwrap_or(v)
    }

    /// `map` (`(n_vertices,)`, −1 = undefined) in the source numbering: `(source_vertices,)`,
    /// −1 for source vertices cleaning dropped.
    pub fn map_in_source(&self, map: &[i32]) -> Vec<i32> {
        if self.kept_vertices.is_empty() {
            return map.to_vec();
        }
        let mut out = vec![-1; self.source_vertices];
        for (v, &t) in map.iter().enumerate() {
            if t >= 0 {
                out[self.source_index(v as u32) as usize] = self.source_index(t as u32) as i32;
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmap::rotations::tests::{
        global, torus_and_embedding, torus_map, N_MAJOR as MAJOR, N_MINOR as MINOR,
    };
    use crate::fmap::SymmetryMap;

    /// A voted map of `kind` with `support` (the report tells the maps apart by it).
    fn sym(kind: SymmetryKind, support: u32, map: Vec<i32>) -> SymmetryMap {
        SymmetryMap {
            kind,
            support,
            reversed: 0.95,
            ..global(map)
        }
    }

    #[test]
    fn a_global_map_repeating_one_ranked_before_it_is_dropped_and_noted_and_nothing_else() {
        let (mesh, emb) = torus_and_embedding();
        let mirror = |i: u32, j: u32| (i, MINOR - j);
        // The same mirror from a second vote group, torn on a twelfth of the torus (the
        // identity there): its images agree with the first's on about 11/12 of the probes.
        let torn = torus_map(|i, j| if i < MAJOR / 12 { (i, j) } else { mirror(i, j) });
        // A second mirror that moves most vertices elsewhere, no repeat of the first.
        let other = torus_map(|i, j| (MAJOR - i, j));
        let maps = vec![
            sym(SymmetryKind::Global, 30, torus_map(mirror)),
            sym(SymmetryKind::Global, 20, torn),
            sym(SymmetryKind::Global, 10, other.clone()),
            // A partial copy of the first mirror is no global repeat.
            sym(SymmetryKind::Partial, 5, torus_map(mirror)),
        ];
        let syms = Symmetries {
            n_verts: mesh.n_verts(),
            maps,
        };
        let all = characterize(
            &mesh,
            &emb,
            &syms,
            &CharacterizeOptions {
                repeat_agreement: 0.0,
                ..Default::default()
            },
        );
        let r = characterize(&mesh, &emb, &syms, &CharacterizeOptions::default());
        assert_eq!(all.symmetries.len(), 4);
        assert_eq!(r.symmetries.len(), 3, "the torn repeat is dropped");
        let supports: Vec<u32> = r.symmetries.iter().map(|s| s.support).collect();
        assert!(!supports.contains(&20), "{supports:?}");
        // Symmetry 0 is the same map either way, and it carries the note.
        assert_eq!(r.symmetries[0].map, all.symmetries[0].map);
        assert_eq!(r.symmetries[0].support, 30);
        assert!(r.symmetries[0]
            .notes
            .iter()
            .any(|n| n.contains("a repeat of this map dropped") && n.contains("support 20")));
        assert!(r.symmetries.iter().any(|s| s.map == other));
        assert!(r.symmetries.iter().any(|s| s.kind == SymmetryKind::Partial));
        assert_eq!(
            (0..3).map(|i| r.symmetries[i].id).collect::<Vec<_>>(),
            [0, 1, 2]
        );
    }

    /// The displacement `‖T − id‖` is 0 for the identity, and a mirror across the ring
    /// (swapping the torus's two halves) carries the shape farther than one across the tube
    /// (folding each cross-section onto itself), as a teddy's left ↔ right mirror carries it
    /// farther than its front ↔ back flip.
    #[test]
    fn displacement_is_zero_for_the_identity_and_larger_for_the_mirror_that_swaps_halves() {
        let (mesh, emb) = torus_and_embedding();
        let maps = vec![
            sym(SymmetryKind::Global, 30, torus_map(|i, j| (i, j))),
            sym(SymmetryKind::Global, 20, torus_map(|i, j| (i, MINOR - j))),
            sym(SymmetryKind::Global, 10, torus_map(|i, j| (MAJOR - i, j))),
        ];
        let syms = Symmetries {
            n_verts: mesh.n_verts(),
            maps,
        };
        let opts = CharacterizeOptions {
            repeat_agreement: 0.0,
            ..Default::default()
        };
        let r = characterize(&mesh, &emb, &syms, &opts);
        let by = |support: u32| {
            r.symmetries
                .iter()
                .find(|s| s.support == support)
                .expect("kept")
                .displacement
        };
        let (identity, tube, ring) = (by(30), by(20), by(10));
        assert_eq!(identity, 0.0);
        assert!(
            tube > 0.0 && ring > 1.5 * tube && ring < 1.0,
            "{tube} {ring}"
        );
    }
}
