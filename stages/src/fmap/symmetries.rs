//! The `fmap` stage's numerics: every voted group becomes a [`SymmetryMap`].

use serde::{Deserialize, Serialize};

use super::arms::{arm_cycle, seed_distortion, turn_pairs};
use super::fit::fit_map;
use super::orient::{orientation_ops, OrientationOps};
use super::orientation::{reversed_area_fraction, vertex_normals};
use super::partial::{distortion, partial_map, probes, PartialOptions, PartialRegion};
use super::rotations;
use super::seeded::{add_extrinsic, unsure_fallback};
use super::start::{dense_map, refine_start, select_start, Seed, Start};
use super::zoomout::{DenseMap, PairSense, ZoomOutOptions};
use crate::bdm::Embedding;
use crate::eigs::Spectrum;
use crate::mesh::Mesh;
use crate::vote::Votes;

/// Global (the whole shape) or partial (a region).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum SymmetryKind {
    /// Defined on every vertex.
    Global,
    /// Defined on a region, −1 elsewhere.
    Partial,
}

/// Where a symmetry's correspondences came from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
pub enum Origin {
    /// A group of the vote (paper §III-G), or a partial one promoted to global.
    #[default]
    Vote,
    /// A mirror plane of the shape in space (`FmapOptions::extrinsic_seeds`).
    Extrinsic,
    /// The turn by one arm of a cycle of alike arms (`FmapOptions::arm_turns`, `arms.rs`).
    Arms,
    /// A power of a rotation found otherwise (`rotations.rs`).
    Composition,
}

/// Parameters of `fmap`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FmapOptions {
    /// The global symmetry's ZoomOut.
    pub zoomout: ZoomOutOptions,
    /// Partial symmetries' regions.
    pub partial: PartialOptions,
    /// Size of a partial symmetry's functional map.
    pub partial_k: usize,
    /// Laplacian-commutativity weight of a partial symmetry's fit (its region does not span
    /// the basis, so the fit needs the prior).
    pub partial_mu: f64,
    /// A partial symmetry defined on at least `promote_coverage` of the vertices whose
    /// distortion is below this fraction of the best global candidate's is refitted as a
    /// global map (the first vote group is not always the reflection), which becomes a global
    /// symmetry when it is more isometric than that candidate; 0 turns this off. Recorded in
    /// the symmetry's notes.
    pub promote_ratio: f64,
    /// Fraction of the vertices a partial symmetry must be defined on to be refitted.
    pub promote_coverage: f64,
    /// Principal planes (0–3, most self-coincident first, see `extrinsic.rs`) whose mirror
    /// pairing of the samples seeds one more global map each, of origin `Extrinsic`; a
    /// seeded map is dropped when it is a part identity (`SEED_MAX_FIXED`), far less
    /// isometric than the voted ones (`MAX_SEED_DISTORTION`) or a repeat (`SAME_MAP`).
    /// `characterize` ranks seeded and voted maps alike (`characterize/choice.rs`). Off by
    /// default, where `unsure_seeds` seeds only the shapes whose vote found no reflection to
    /// trust: each seed costs one more global map (TOSCA 5k, 2 threads, cold: 0.42 s per mesh
    /// without seeds, 0.92 s with 3, measured before issue 29's later stops).
    pub extrinsic_seeds: usize,
    /// When no voted global map is a reflection to trust, that many principal planes seed
    /// one more global map each, as `extrinsic_seeds` does on every shape (ignored when that
    /// is set; 0: off). A voted map is trusted when its confidence (`characterize::confidence`
    /// of its distortion and involution error, the measures `characterize` reports) reaches
    /// `characterize::LOW_CONFIDENCE`, the line below which `symflow run` warns, and it is no
    /// part identity (at most 0.2 of its vertices fixed, `SEED_MAX_FIXED`). The fallback
    /// is logged and noted on the first voted map. On the shared data 9 of 98 shapes trigger
    /// it (SHREC'07 teddies 162 and 177, octopuses 126 and 128, five camel poses): on teddy 162
    /// a seeded map is the one that follows the ground-truth mirror, on camel-gallop-08 the
    /// vote found only a torn turn. 3, every plane: the planes are ranked by how well the shape
    /// coincides with its mirror in space, not by symmetry, and with 1 teddy 162's only seed is
    /// its front ↔ back plane (`docs/sensitivity.md` § Seeds when unsure).
    pub unsure_seeds: usize,
    /// Seed one more global map, a rotation, from a cycle of alike arms when the shape has
    /// one (`arms.rs`): the turn by one arm. Kept when it keeps the orientation, has an
    /// order, and is as isometric as a member of the symmetry group
    /// (`rotations::MEMBER_DISTORTION`); its powers then follow by composition. The seed is
    /// checked before its ZoomOut runs, so a shape whose alike tips are no arms of a turn
    /// (legs, head and tail) costs only the seed (15 ms on 52k vertices; a refined seed one
    /// more global map). Sensitivity: `docs/sensitivity.md` § Turns.
    pub arm_turns: bool,
    /// A further voted global map whose start, chosen on the samples, is more than this
    /// multiple of the first voted global map's distortion there (at least
    /// `rotations::DISTORTION_FLOOR`) is dropped before its dense refinement, noted on the
    /// first map; 0 refines them all. Such a map is dropped after refinement anyway (above
    /// `rotations::MEMBER_DISTORTION` × the best dense one's) unless the refinement lowers its
    /// distortion a lot: on the shared data the highest start ratio of a kept map is 4.4
    /// (refined from 0.078 to 0.034), so 8 is about twice that; the maps it drops there start
    /// at 9.8–19.2. Sensitivity: `docs/sensitivity.md` § Further global maps.
    pub pre_drop: f64,
}

impl Default for FmapOptions {
    fn default() -> Self {
        Self {
            zoomout: ZoomOutOptions::default(),
            partial: PartialOptions::default(),
            partial_k: 30,
            partial_mu: 0.1,
            promote_ratio: 0.2,
            promote_coverage: 0.4,
            extrinsic_seeds: 0,
            unsure_seeds: 3,
            arm_turns: true,
            pre_drop: 8.0,
        }
    }
}

/// One symmetry as a functional map and a vertex map.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SymmetryMap {
    /// Global or partial.
    pub kind: SymmetryKind,
    /// Voted, or seeded by a mirror plane.
    pub origin: Origin,
    /// The voted vertex pairs it came from (an extrinsic seed's: sample, image).
    pub pairs: Vec<[u32; 2]>,
    /// Voting support.
    pub support: u32,
    /// `C`, `(k, k)` column-major, in the shape's eigenbasis (`Φ C ≈ Π Φ`).
    pub fmap: Vec<f64>,
    /// Size of `C`.
    pub k: usize,
    /// Image of each vertex, or −1 outside the region, `(n_verts,)`.
    pub map: Vec<i32>,
    /// How the map was made.
    pub notes: Vec<String>,
    /// Fraction of probe triangles whose orientation the map reverses (`orientation.rs`):
    /// about 1 for a reflection, about 0 for a rotation.
    pub reversed: f64,
    /// A global map that keeps the orientation: its order as a rotation (`rotations.rs`).
    pub order: Option<u32>,
}

impl SymmetryMap {
    /// A global symmetry from its dense map.
    pub(super) fn global(d: DenseMap, origin: Origin, pairs: Vec<[u32; 2]>, support: u32) -> Self {
        Self {
            kind: SymmetryKind::Global,
            origin,
            pairs,
            support,
            fmap: d.fmap,
            k: d.k,
            map: d.map.into_iter().map(|t| t as i32).collect(),
            notes: d.notes,
            reversed: 0.5,
            order: None,
        }
    }
}

/// Every symmetry of one mesh.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Symmetries {
    /// Vertices of the mesh.
    pub n_verts: usize,
    /// The symmetries, in voting order.
    pub maps: Vec<SymmetryMap>,
}

/// Lumped (barycentric) vertex areas normalized to sum 1, `(n_verts,)`.
pub fn vertex_areas(mesh: &Mesh) -> Vec<f64> {
    let mut a = vec![0.0; mesh.n_verts()];
    for (f, face) in mesh.faces.iter().enumerate() {
        let third = mesh.face_area(f) / 3.0;
        for &v in face {
            a[v as usize] += third;
        }
    }
    let total: f64 = a.iter().sum();
    if total > 0.0 {
        a.iter_mut().for_each(|x| *x /= total);
    }
    a
}

/// What a seeded global map is computed from: the mesh, its spectrum (`evecs (n_verts, k)`),
/// its biharmonic embedding and its lumped vertex areas normalized to sum 1, `(n_verts,)`.
#[derive(Clone, Copy)]
pub(super) struct Shape<'a> {
    pub mesh: &'a Mesh,
    pub spec: &'a Spectrum,
    pub emb: &'a Embedding,
    pub mass: &'a [f64],
    /// The orientation operators at the ZoomOut's `k_final` (`None` when its term is off).
    pub orient: Option<&'a OrientationOps>,
    /// The mesh's genus (`mesh::genus`), computed once for every seed's map.
    pub genus: Option<i64>,
    /// The mesh's edge graph, built once for every seed's map.
    pub graph: &'a crate::geodesic::EdgeGraph,
}

impl<'a> Shape<'a> {
    /// What `zoomout` makes a dense map of: this shape and `pairs`.
    fn seed(&self, pairs: &'a [[u32; 2]], sense: PairSense, opts: &'a ZoomOutOptions) -> Seed<'a> {
        Seed {
            mesh: self.mesh,
            spec: self.spec,
            emb: self.emb,
            mass: self.mass,
            pairs,
            sense,
            orient: self.orient,
            opts,
            genus: self.genus,
            graph: self.graph,
        }
    }

    /// The dense map seeded by `pairs` (as `start::dense_map`).
    pub(super) fn dense(
        &self,
        pairs: &[[u32; 2]],
        sense: PairSense,
        opts: &ZoomOutOptions,
    ) -> DenseMap {
        dense_map(&self.seed(pairs, sense, opts))
    }
}

/// Maps every group of `votes`.
pub fn symmetry_maps(
    mesh: &Mesh,
    spec: &Spectrum,
    emb: &Embedding,
    votes: &Votes,
    opts: &FmapOptions,
) -> Symmetries {
    let n = spec.n_verts;
    let mass = vertex_areas(mesh);
    let orient = (opts.zoomout.orient > 0.0)
        .then(|| orientation_ops(mesh, spec, opts.zoomout.k_final.max(opts.zoomout.select_at)));
    let graph = crate::geodesic::EdgeGraph::new(mesh);
    let shape = Shape {
        mesh,
        spec,
        emb,
        mass: &mass,
        orient: orient.as_ref(),
        genus: crate::mesh::genus(mesh),
        graph: &graph,
    };
    // Every vertex's nearest sample along the edges (the cells of `PartialRegion::Cover`).
    let cell: Vec<u32> = graph
        .voronoi(&votes.samples)
        .into_iter()
        .map(|l| votes.samples.get(l as usize).copied().unwrap_or(u32::MAX))
        .collect();
    // Groups are independent: mapped in parallel (each result depends on its group only).
    use rayon::prelude::*;
    // Global groups first choose their starts on the samples; a further one far less
    // isometric there than the first is dropped before its dense refinement.
    let starts: Vec<Option<Start>> = votes
        .groups
        .par_iter()
        .map(|g| {
            g.global
                .then(|| select_start(&shape.seed(&g.pairs, PairSense::Swap, &opts.zoomout)))
        })
        .collect();
    let (starts, early) = drop_before_refinement(emb, starts, opts.pre_drop);
    let maps: Vec<Option<SymmetryMap>> = votes
        .groups
        .par_iter()
        .zip(starts.into_par_iter())
        .enumerate()
        .map(|(i, (g, start))| {
            let t0 = std::time::Instant::now();
            let out = if g.global {
                let seed = shape.seed(&g.pairs, PairSense::Swap, &opts.zoomout);
                let d = refine_start(&seed, start?);
                SymmetryMap::global(d, Origin::Vote, g.pairs.clone(), g.support)
            } else {
                let p = partial_map(emb, &graph, &g.pairs, &cell, &opts.partial);
                let k = opts.partial_k.clamp(1, spec.k);
                let map_u: Vec<u32> = p.map.iter().map(|&t| t.max(0) as u32).collect();
                let fmap = fit_map(
                    &spec.evecs,
                    n,
                    &spec.evals,
                    &mass,
                    &map_u,
                    &p.region,
                    k,
                    opts.partial_mu,
                );
                SymmetryMap {
                    kind: SymmetryKind::Partial,
                    origin: Origin::Vote,
                    pairs: g.pairs.clone(),
                    support: g.support,
                    fmap,
                    k,
                    map: p.map,
                    notes: vec![match opts.partial.region {
                        PartialRegion::Cover => format!(
                            "region of {} vertices (within the cover radius {:.4} of the \
                             pairs' samples), probe distortion {:.4}",
                            p.region.len(),
                            p.radius,
                            p.probe_distortion
                        ),
                        PartialRegion::Grown => format!(
                            "region of {} vertices, radius {:.4}, probe distortion {:.4}",
                            p.region.len(),
                            p.radius,
                            p.probe_distortion
                        ),
                    }],
                    reversed: 0.5,
                    order: None,
                }
            };
            tracing::debug!(
                group = i,
                global = g.global,
                seconds = t0.elapsed().as_secs_f64(),
                "fmap group"
            );
            Some(out)
        })
        .collect();
    let mut maps: Vec<SymmetryMap> = maps.into_iter().flatten().collect();
    if let Some(first) = maps
        .iter_mut()
        .find(|m| m.kind == SymmetryKind::Global && m.origin == Origin::Vote)
    {
        first.notes.extend(early);
    }
    drop_far_globals(emb, &mut maps);
    promote_whole_partial(shape, &mut maps, opts);
    let seeds = if opts.extrinsic_seeds > 0 {
        opts.extrinsic_seeds
    } else {
        unsure_fallback(emb, &mut maps, opts.unsure_seeds)
    };
    if seeds > 0 {
        add_extrinsic(shape, &votes.samples, &mut maps, opts, seeds);
    }
    if opts.arm_turns {
        add_arm_turn(shape, &votes.samples, &mut maps, opts);
    }
    rotations::close_group(mesh, emb, &mut maps);
    rotations::classify(mesh, emb, &mut maps);
    Symmetries { n_verts: n, maps }
}

/// Drops the further voted global groups' starts (`starts[i]`, `None` for a partial group)
/// whose distortion on the samples is above `factor` × the first global group's (at least
/// [`rotations::DISTORTION_FLOOR`]), before they are refined; returns the starts left and a
/// note per drop. Nothing is dropped when `factor` is 0 or the first start is a part identity
/// (fixing more than [`SEED_MAX_FIXED`] of its probes: too isometric to measure others by).
fn drop_before_refinement(
    emb: &Embedding,
    mut starts: Vec<Option<Start>>,
    factor: f64,
) -> (Vec<Option<Start>>, Vec<String>) {
    let mut notes = Vec::new();
    let Some(first) = starts.iter().position(Option::is_some) else {
        return (starts, notes);
    };
    let reference = starts[first]
        .as_ref()
        .map(|s| (s.distortion(), s.fixed_fraction(emb, FIXED_RADIUS)));
    let Some((d0, fixed0)) = reference else {
        return (starts, notes);
    };
    let bound = factor * d0.max(rotations::DISTORTION_FLOOR);
    for (i, slot) in starts.iter_mut().enumerate().skip(first + 1) {
        let Some(d) = slot.as_ref().map(Start::distortion) else {
            continue;
        };
        if factor > 0.0 && fixed0 <= SEED_MAX_FIXED && d > bound {
            *slot = None;
            let note = format!(
                "the further voted global map of group {i} dropped before refinement: its \
                 start's distortion on the samples, {d:.4}, is above {factor} × the first \
                 one's ({:.4}, pre_drop)",
                d0.max(rotations::DISTORTION_FLOOR)
            );
            tracing::info!("{note}");
            notes.push(note);
        }
    }
    (starts, notes)
}

/// Drops the voted global maps after the first group's that are far less isometric than the
/// best voted one that is no part identity (sending at most [`SEED_MAX_FIXED`] of the vertices
/// exactly to themselves): distortion above [`rotations::MEMBER_DISTORTION`] × the best's (at least
/// [`rotations::DISTORTION_FLOOR`]), the bound the symmetry group's members keep. A further
/// extraction of the vote (`vote.second_global`) finds a second mirror where a shape has
/// one (a table), and on an animal also the front ↔ back pairing of its legs, which is no
/// global symmetry (0.028 against the mirror's 0.000 on the built-in creature). The first
/// group's map is always kept; each drop is noted on it.
fn drop_far_globals(emb: &Embedding, maps: &mut Vec<SymmetryMap>) {
    let voted: Vec<(usize, f64)> = maps
        .iter()
        .enumerate()
        .filter(|(_, m)| m.kind == SymmetryKind::Global && m.origin == Origin::Vote)
        .map(|(i, m)| (i, whole_distortion(emb, &m.map)))
        .collect();
    let Some(&(first, _)) = voted.first() else {
        return;
    };
    // A part identity is very isometric and no measure of the others (SHREC'07 octopus 126:
    // a map sending 38 % of the vertices exactly to themselves, distortion 0.020). Counted
    // exactly fixed, not near fixed: a mirror keeps the band along its plane near itself,
    // and with a tail on the plane that band passes 0.2 of the probes (the lion of
    // nogt_selfsymm 0.21, exactly fixed 0.066; three TOSCA high-res mirrors 0.205–0.21).
    let clear: Vec<f64> = voted
        .iter()
        .filter(|&&(i, _)| fixed_fraction(&maps[i].map) <= SEED_MAX_FIXED)
        .map(|v| v.1)
        .collect();
    if clear.is_empty() {
        return;
    }
    let best = clear
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min)
        .max(rotations::DISTORTION_FLOOR);
    let bound = rotations::MEMBER_DISTORTION * best;
    let far: Vec<(usize, f64)> = voted
        .into_iter()
        .filter(|&(i, d)| i != first && d > bound)
        .collect();
    for &(i, d) in far.iter().rev() {
        maps.remove(i);
        let note = format!(
            "a further voted global map (distortion {d:.4}) dropped: above {} × the best \
             voted one's ({best:.4})",
            rotations::MEMBER_DISTORTION
        );
        tracing::info!("{note}");
        maps[first].notes.push(note);
    }
}

/// A seeded map *repeats* a global map already found when this fraction of probe vertices
/// or more have images within [`NEAR`] × the diameter of that map's (biharmonic distance).
pub const SAME_MAP: f64 = 0.8;
/// See [`SAME_MAP`].
/// Sensitivity: `docs/sensitivity.md` § Constants of the fmap stage.
const NEAR: f64 = 0.05;
/// A seeded map is dropped when more than this fraction of probe vertices stay within
/// [`FIXED_RADIUS`] × diameter of themselves: a mirror seed of a posed human (front ↔ back)
/// can fall into the identity on the torso, fixing 25–37 % of it, where the reflection
/// fixes 2–5 % (the thin band along its plane). `characterize` orders global maps that fix
/// more than 20 % of the area last for the same reason.
/// Sensitivity: `docs/sensitivity.md` § Constants of the fmap stage.
pub(super) const SEED_MAX_FIXED: f64 = 0.2;
/// See [`SEED_MAX_FIXED`].
const FIXED_RADIUS: f64 = 0.01;

/// 200 evenly spaced vertices among those where every map of `maps` is defined.
pub(super) fn defined_probes(maps: &[&[i32]]) -> Vec<u32> {
    let n = maps.first().map_or(0, |m| m.len());
    let all: Vec<u32> = (0..n as u32)
        .filter(|&v| maps.iter().all(|m| m[v as usize] >= 0))
        .collect();
    probes(&all, 200)
}

/// Fraction of 200 probe vertices that `map` sends within [`FIXED_RADIUS`] × diameter of
/// themselves.
pub(super) fn near_fixed_fraction(emb: &Embedding, map: &[i32]) -> f64 {
    let pr = defined_probes(&[map]);
    let fixed = pr
        .iter()
        .filter(|&&v| emb.dist(v as usize, map[v as usize] as usize) < FIXED_RADIUS * emb.diameter)
        .count();
    fixed as f64 / pr.len().max(1) as f64
}

/// Fraction of 200 probe vertices whose images under `a` and `b` are within
/// [`NEAR`] × diameter of each other.
pub fn agreement(emb: &Embedding, a: &[i32], b: &[i32]) -> f64 {
    let pr = defined_probes(&[a, b]);
    let near = pr
        .iter()
        .filter(|&&v| {
            let (x, y) = (a[v as usize] as usize, b[v as usize] as usize);
            emb.dist(x, y) < NEAR * emb.diameter
        })
        .count();
    near as f64 / pr.len().max(1) as f64
}

/// The distortion of each global map of `maps` that is no part identity (fixing at most
/// [`SEED_MAX_FIXED`] of the probes): what a seeded map is measured against.
pub(super) fn clear_global_distortions(emb: &Embedding, maps: &[SymmetryMap]) -> Vec<f64> {
    maps.iter()
        .filter(|m| {
            m.kind == SymmetryKind::Global && near_fixed_fraction(emb, &m.map) <= SEED_MAX_FIXED
        })
        .map(|m| whole_distortion(emb, &m.map))
        .collect()
}

/// Appends the turn by one arm of `samples`' cycle of alike arms (`arms.rs`), when the
/// shape has one and its seed and map pass the checks below; each decision is logged, a
/// turn not kept is noted on the first global map, and a kept one's notes say where it came
/// from.
///
/// The reference is the best distortion among the global maps that are no part identity
/// (at least [`rotations::DISTORTION_FLOOR`]); the seed and the map must be within
/// [`rotations::MEMBER_DISTORTION`] × it, the bound of the group's members. The map must
/// also keep the orientation ([`rotations::KEEPS`]), return to the identity within
/// `rotations::MAX_ORDER` turns, move the shape, and repeat no global map.
fn add_arm_turn(shape: Shape, samples: &[u32], maps: &mut Vec<SymmetryMap>, opts: &FmapOptions) {
    let Shape { mesh, emb, .. } = shape;
    let t0 = std::time::Instant::now();
    let Some(cycle) = arm_cycle(emb, samples) else {
        return;
    };
    let reference = clear_global_distortions(emb, maps)
        .into_iter()
        .fold(f64::INFINITY, f64::min);
    let bound = rotations::MEMBER_DISTORTION
        * if reference.is_finite() {
            reference.max(rotations::DISTORTION_FLOOR)
        } else {
            rotations::DISTORTION_FLOOR
        };
    let pairs = turn_pairs(emb, &cycle, samples);
    let seed = seed_distortion(emb, &pairs);
    let what = format!(
        "arm turn: a cycle of {} alike arms, seed distortion {seed:.4}",
        cycle.tips.len()
    );
    tracing::debug!(seconds = t0.elapsed().as_secs_f64(), "arm turn seed");
    // A decision against the turn is noted on the first global map, as the other drops are.
    let record = |maps: &mut Vec<SymmetryMap>, note: String| {
        tracing::info!("{note}");
        if let Some(first) = maps.iter_mut().find(|m| m.kind == SymmetryKind::Global) {
            first.notes.push(note);
        }
    };
    if seed > bound {
        record(maps, format!("{what} > {bound:.4}: no turn, not refined"));
        return;
    }
    let d = shape.dense(&pairs, PairSense::Directed, &opts.zoomout);
    let map: Vec<i32> = d.map.iter().map(|&t| t as i32).collect();
    let dist = whole_distortion(emb, &map);
    let reversed = reversed_area_fraction(mesh, &vertex_normals(mesh), &map);
    let probes = defined_probes(&[&map]);
    let order = rotations::rotation_order(emb, &probes, &map);
    let verdict = if dist > bound {
        Some(format!("distortion {dist:.4} > {bound:.4}"))
    } else if reversed >= rotations::KEEPS {
        Some(format!("reverses {reversed:.2} of the area (no turn)"))
    } else if order.is_none() {
        Some("no order (its powers do not return)".to_string())
    } else if near_fixed_fraction(emb, &map) > SEED_MAX_FIXED {
        Some("part identity".to_string())
    } else {
        maps.iter()
            .position(|g| {
                g.kind == SymmetryKind::Global && agreement(emb, &g.map, &map) >= SAME_MAP
            })
            .map(|i| format!("repeats global map {i}"))
    };
    if let Some(why) = verdict {
        record(maps, format!("{what}: its map dropped, {why}"));
        return;
    }
    tracing::info!("{what}: a turn of order {order:?}, distortion {dist:.4}");
    let mut m = SymmetryMap::global(d, Origin::Arms, pairs, 0);
    m.notes.insert(
        0,
        format!("{what}; the map's distortion {dist:.4} (bound {bound:.4})"),
    );
    maps.push(m);
}

/// A map fixing more than this fraction of the vertices is near the identity (which has no
/// distortion at all), never a reflection: it is neither promoted nor accepted as a refit.
/// Sensitivity: `docs/sensitivity.md` § Constants of the fmap stage.
const MAX_FIXED: f64 = 0.25;

/// Fraction of the vertices `map` sends to themselves.
pub(super) fn fixed_fraction(map: &[i32]) -> f64 {
    let fixed = map
        .iter()
        .enumerate()
        .filter(|&(v, &t)| t == v as i32)
        .count();
    fixed as f64 / map.len().max(1) as f64
}

/// Fraction of the vertices `map` is defined on.
fn defined_fraction(map: &[i32]) -> f64 {
    map.iter().filter(|&&t| t >= 0).count() as f64 / map.len().max(1) as f64
}

/// Biharmonic distortion of `map` on 200 evenly spaced vertices (unmapped ones skipped).
pub(super) fn whole_distortion(emb: &Embedding, map: &[i32]) -> f64 {
    let pr = defined_probes(&[map]);
    let images: Vec<u32> = pr.iter().map(|&v| map[v as usize] as u32).collect();
    distortion(emb, &pr, &images)
}

/// Refits, as a global map, the most isometric partial symmetry that is defined on at least
/// `promote_coverage` of the vertices, when its distortion is below `promote_ratio` × the best global candidate's; the
/// refit becomes a global symmetry when it is more isometric than that candidate and not
/// near the identity (at most [`MAX_FIXED`] of the vertices fixed).
fn promote_whole_partial(shape: Shape, maps: &mut [SymmetryMap], opts: &FmapOptions) {
    let emb = shape.emb;
    if !(opts.promote_ratio > 0.0) {
        return;
    }
    let best_global = maps
        .iter()
        .filter(|m| m.kind == SymmetryKind::Global)
        .map(|m| whole_distortion(emb, &m.map))
        .fold(f64::INFINITY, f64::min);
    let candidate = maps
        .iter()
        .enumerate()
        .filter(|(_, m)| {
            m.kind == SymmetryKind::Partial
                && defined_fraction(&m.map) >= opts.promote_coverage
                && fixed_fraction(&m.map) <= MAX_FIXED
        })
        .map(|(i, m)| (i, whole_distortion(emb, &m.map)))
        .filter(|&(_, d)| d < opts.promote_ratio * best_global)
        .min_by(|a, b| a.1.total_cmp(&b.1));
    let Some((i, partial_d)) = candidate else {
        return;
    };
    let d = shape.dense(&maps[i].pairs, PairSense::Swap, &opts.zoomout);
    let map: Vec<i32> = d.map.into_iter().map(|t| t as i32).collect();
    let global_d = whole_distortion(emb, &map);
    let m = &mut maps[i];
    let fixed = fixed_fraction(&map);
    let accept = global_d < best_global && fixed <= MAX_FIXED;
    let verdict = if accept {
        "promoted to global"
    } else {
        "kept partial"
    };
    let note = format!(
        "{verdict}: a partial group defined on {:.0} % of the vertices with distortion {partial_d:.4} < \
         {} × the global candidate's {best_global:.4}; its global refit has {global_d:.4} \
         and fixes {:.1} % of the vertices",
        100.0 * defined_fraction(&m.map),
        opts.promote_ratio,
        100.0 * fixed
    );
    tracing::info!("{note}");
    m.notes.insert(0, note);
    if accept {
        m.kind = SymmetryKind::Global;
        m.fmap = d.fmap;
        m.k = d.k;
        m.map = map;
        m.notes.extend(d.notes);
    }
}
