//! Does a reflection take every part of the shape across its fixed curve, as a mirror does?
//!
//! An intrinsic reflection `T` whose fixed curve `Fix` splits the surface into the two halves
//! it swaps moves each point `x` by exactly `2 d(x, Fix)`: any path from `x` to `T(x)`
//! crosses `Fix`, and the path through the nearest fixed point `p` has length
//! `d(x, p) + d(T p, T x) = 2 d(x, Fix)`. A map that mirrors the body but flips a limb onto
//! itself (a leg's inner side sent to its outer side, SHREC'07's held-out armadillos) moves
//! that limb's points far less: they stay on their own side. Its biharmonic distortion does
//! not show it, since a limb flipped onto itself is close to an isometry of the limb.
//!
//! The premise needs a curve that separates: it holds on a surface of genus 0 (a sphere,
//! with boundary loops or pinched vertices), not across a cup's handle or a chair's holes,
//! where a mirror's fixed set can leave the halves joined (`mesh::genus`).
//!
//! The measure ([`own_side`]), with distances along mesh edges over `√area`:
//! - `Fix`: the largest connected piece of the vertices the map moves less than two median
//!   edge lengths (Euclidean), joined with every other such piece within `merge` of it, again
//!   until none is that near. A correct map leaves its midline in pieces where it moves it by
//!   a few edges; `merge` closes those gaps, while a flipped limb's own fixed lines stay apart
//!   where they are farther than `merge` from the midline.
//! - Of `probes` vertices at least `far` from `Fix` (evenly spaced by index), the fraction
//!   that the map moves less than `d(x, Fix)`, half of what a mirror would.
//!
//! Measured in Python first (`experiments/own_side.py`) on the held-out shapes and the shared
//! data; calibration and sensitivity: `docs/sensitivity.md` § Confidence, own side.

use rayon::prelude::*;

use super::choice::is_reflection;
use super::report::{CharacterizeOptions, CharacterizedSymmetry};
use crate::geodesic::EdgeGraph;
use crate::mesh::{genus, norm, sub, Mesh, UnionFind};

/// What [`own_side`] measured on one map.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OwnSide {
    /// Fraction of the vertices moved less than two median edge lengths.
    pub fixed: f64,
    /// Fraction of the vertices in `Fix` (the joined pieces).
    pub main: f64,
    /// Fraction of the probes the map moves less than their distance to `Fix`.
    pub own_side: f64,
    /// Probes measured.
    pub probes: usize,
}

/// What [`own_side`] reads of the mesh alone, built once for every map of it: the edge
/// graph, `√area` and the median edge length (the "moved less" bound is two of them).
pub(crate) struct OwnSideMesh<'a> {
    mesh: &'a Mesh,
    graph: EdgeGraph,
    scale: f64,
    /// Median edge length; `None` when the mesh has no edge.
    median_edge: Option<f64>,
}

impl<'a> OwnSideMesh<'a> {
    /// The graph and lengths of `mesh`.
    pub(crate) fn new(mesh: &'a Mesh) -> Self {
        let graph = EdgeGraph::new(mesh);
        let mut lengths: Vec<f64> = (0..mesh.n_verts())
            .flat_map(|v| graph.neighbours(v).iter().map(|&(_, l)| l))
            .collect();
        let median_edge = (!lengths.is_empty()).then(|| {
            let mid = lengths.len() / 2;
            *lengths.select_nth_unstable_by(mid, f64::total_cmp).1
        });
        Self {
            mesh,
            graph,
            scale: mesh.area().sqrt(),
            median_edge,
        }
    }
}

/// The own-side measure of the vertex map `map` (`(n_verts,)`, `T(v)` or −1) on `mesh`:
/// `probes` vertices at least `far` from `Fix`, pieces within `merge` joined (both in
/// `√area`). `None` when the map fixes no vertex or no mapped vertex is `far` from `Fix`.
/// Several maps of one mesh: [`own_side_on`] with one [`OwnSideMesh`].
pub fn own_side(mesh: &Mesh, map: &[i32], probes: usize, far: f64, merge: f64) -> Option<OwnSide> {
    own_side_on(&OwnSideMesh::new(mesh), map, probes, far, merge)
}

/// [`own_side`] on a mesh whose graph and lengths are built (`ctx`).
pub(crate) fn own_side_on(
    ctx: &OwnSideMesh<'_>,
    map: &[i32],
    probes: usize,
    far: f64,
    merge: f64,
) -> Option<OwnSide> {
    let OwnSideMesh {
        mesh,
        ref graph,
        scale,
        median_edge,
    } = *ctx;
    let n = mesh.n_verts();
    let h = median_edge.filter(|_| probes > 0)?;
    let p = &mesh.positions;
    let fixed: Vec<bool> = (0..n)
        .map(|v| map[v] >= 0 && norm(sub(p[map[v] as usize], p[v])) < 2.0 * h)
        .collect();
    let n_fixed = fixed.iter().filter(|&&f| f).count();
    if n_fixed == 0 {
        return None;
    }
    let (dist, n_main) = fixed_curve(graph, &fixed, merge * scale);
    let pool: Vec<u32> = (0..n as u32)
        .filter(|&v| map[v as usize] >= 0 && dist[v as usize] >= far * scale)
        .filter(|&v| dist[v as usize].is_finite())
        .collect();
    if pool.is_empty() {
        return None;
    }
    let k = probes.min(pool.len());
    let picks: Vec<u32> = (0..k).map(|i| pool[i * pool.len() / k]).collect();
    let stay = picks
        .par_iter()
        .map_init(
            || graph.scratch(),
            |scratch, &x| {
                let image = map[x as usize] as u32;
                graph
                    .distance_below(p, x, image, dist[x as usize], scratch)
                    .is_some()
            },
        )
        .filter(|&stays| stays)
        .count();
    Some(OwnSide {
        fixed: n_fixed as f64 / n as f64,
        main: n_main as f64 / n as f64,
        own_side: stay as f64 / k as f64,
        probes: k,
    })
}

/// Records `own_side` on every reflection of `syms` (global, no order, reversing the
/// orientation) when `mesh` has genus 0, for the rule (`choice.rs`, branch 6) and symmetry
/// 0's confidence ([`scale_by_own_side`]). Returns why nothing was measured when the genus
/// is not 0 (`None` otherwise, or when `own_side_probes` is 0: off). A reflection the
/// measure cannot read (no fixed vertex, or none far from it) is noted and left `None`.
pub(crate) fn measure_own_side(
    mesh: &Mesh,
    syms: &mut [CharacterizedSymmetry],
    opts: &CharacterizeOptions,
) -> Option<String> {
    if opts.own_side_probes == 0 || !syms.iter().any(is_reflection) {
        return None;
    }
    let g = genus(mesh);
    if g != Some(0) {
        let g = g.map_or("not one whole number".to_string(), |g| g.to_string());
        return Some(format!(
            "own side not measured: the mesh's genus is {g}, not 0 (a mirror's fixed set need \
             not separate the halves)"
        ));
    }
    let (probes, far, merge) = (opts.own_side_probes, opts.own_side_far, opts.own_side_merge);
    let ctx = OwnSideMesh::new(mesh);
    for s in syms.iter_mut().filter(|s| is_reflection(s)) {
        match own_side_on(&ctx, &s.map, probes, far, merge) {
            Some(m) => s.own_side = Some(m.own_side),
            None => s
                .notes
                .push("own side not measured: no fixed vertex, or none far from it".into()),
        }
    }
    None
}

/// Symmetry 0 (`syms[0]`), when [`measure_own_side`] measured it: multiplies its confidence
/// by `1 − own_side`, noted. `unmeasured`, the genus note of [`measure_own_side`], is noted
/// on a reflection symmetry 0; any other case is left as it is.
pub(crate) fn scale_by_own_side(
    syms: &mut [CharacterizedSymmetry],
    opts: &CharacterizeOptions,
    unmeasured: Option<&str>,
) {
    let Some(s) = syms.first_mut() else { return };
    if !is_reflection(s) {
        return;
    }
    if let Some(why) = unmeasured {
        s.notes.push(why.to_string());
    }
    let Some(own) = s.own_side.filter(|&o| o > 0.0) else {
        return;
    };
    let (far, merge) = (opts.own_side_far, opts.own_side_merge);
    s.notes.push(format!(
        "confidence {:.2} × {:.2}: {:.0} % of the probes stay on their own side of the fixed \
         curve, as a part flipped onto itself does (own_side_far {far}, own_side_merge \
         {merge})",
        s.confidence,
        1.0 - own,
        100.0 * own,
    ));
    s.confidence *= 1.0 - own;
}

/// Every vertex's distance to `Fix` (`(n_verts,)`) and the vertices in it: the largest
/// connected piece of the `fixed` vertices, joined with the pieces within `merge` (absolute).
fn fixed_curve(graph: &EdgeGraph, fixed: &[bool], merge: f64) -> (Vec<f64>, usize) {
    let n = fixed.len();
    let mut pieces = UnionFind::new(n);
    for v in (0..n).filter(|&v| fixed[v]) {
        for &(w, _) in graph.neighbours(v) {
            if fixed[w as usize] {
                pieces.union(v as u32, w);
            }
        }
    }
    let piece: Vec<u32> = (0..n as u32)
        .map(|v| {
            if fixed[v as usize] {
                pieces.find(v)
            } else {
                u32::MAX
            }
        })
        .collect();
    let mut size = vec![0usize; n];
    for &r in piece.iter().filter(|&&r| r != u32::MAX) {
        size[r as usize] += 1;
    }
    // The largest piece; the lowest root among equals, so that the result is deterministic.
    let largest = (0..n)
        .max_by_key(|&r| (size[r], std::cmp::Reverse(r)))
        .unwrap_or(0) as u32;
    let mut inside = vec![false; n];
    inside[largest as usize] = true;
    let mut dist = vec![f64::INFINITY; n];
    let mut members = 0;
    // The pieces that joined last: the distances grow from them, then join what they reach.
    let mut fresh = vec![false; n];
    fresh[largest as usize] = true;
    loop {
        let sources: Vec<u32> = (0..n as u32)
            .filter(|&v| piece[v as usize] != u32::MAX && fresh[piece[v as usize] as usize])
            .collect();
        if sources.is_empty() {
            return (dist, members);
        }
        members += sources.len();
        graph.lower_from(&sources, &mut dist);
        fresh.fill(false);
        for v in 0..n {
            let r = piece[v];
            if r != u32::MAX && !inside[r as usize] && dist[v] < merge {
                inside[r as usize] = true;
                fresh[r as usize] = true;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmap::SymmetryKind;
    use crate::shapes;

    /// On a capsule along z, the mirror z → −z moves every point across its fixed circle: no
    /// probe stays on its own side. The same mirror with its top (z > 0.5) folded onto
    /// itself instead (x → −x there, about a line apart from the circle) keeps points of the
    /// top on their own side; the identity leaves no probe away from its fixed set.
    #[test]
    fn a_mirror_sends_every_probe_across_and_a_folded_top_keeps_its_own() {
        let mesh = shapes::capsule(1.0, 1.5, 32, 8, 12);
        let nearest = |q: [f64; 3]| -> i32 {
            (0..mesh.n_verts())
                .min_by(|&a, &b| {
                    norm(sub(mesh.positions[a], q)).total_cmp(&norm(sub(mesh.positions[b], q)))
                })
                .unwrap() as i32
        };
        let map = |fold: f64| -> Vec<i32> {
            let p = mesh.positions.iter();
            p.map(|&[x, y, z]| nearest(if z > fold { [-x, y, z] } else { [x, y, -z] }))
                .collect()
        };
        let m = own_side(&mesh, &map(f64::INFINITY), 100, 0.05, 0.06).expect("a circle");
        assert_eq!(m.probes, 100);
        assert_eq!(m.own_side, 0.0, "{m:?}");
        assert!(m.main > 0.0 && m.main <= m.fixed && m.fixed < 0.2, "{m:?}");
        let f = own_side(&mesh, &map(0.5), 100, 0.05, 0.06).expect("fixed lines");
        assert!(f.own_side > 0.1, "{f:?}");
        // Joining every piece (a merge as long as the shape) puts the top's line in Fix,
        // where the fold is a mirror across it: fewer probes stay.
        let joined = own_side(&mesh, &map(0.5), 100, 0.05, 10.0).expect("fixed lines");
        assert!(
            joined.main > f.main && joined.own_side < f.own_side,
            "{joined:?} {f:?}"
        );
        let id: Vec<i32> = (0..mesh.n_verts() as i32).collect();
        assert_eq!(own_side(&mesh, &id, 100, 0.05, 0.06), None);
    }

    /// Every reflection of a genus-0 mesh is measured; symmetry 0's confidence is scaled by
    /// `1 − own_side` only when it is such a reflection and the measure is on; a torus
    /// (genus 1) is noted on symmetry 0 and not measured, a turn is left.
    #[test]
    fn only_a_reflection_of_a_genus_0_mesh_is_measured_and_scaled() {
        use crate::characterize::choice::tests::sym;
        use crate::fmap::Origin::Vote;
        let mesh = shapes::capsule(1.0, 1.5, 32, 8, 12);
        let folded: Vec<i32> = {
            let p = &mesh.positions;
            let nearest = |q: [f64; 3]| {
                (0..p.len())
                    .min_by(|&a, &b| norm(sub(p[a], q)).total_cmp(&norm(sub(p[b], q))))
                    .unwrap() as i32
            };
            p.iter()
                .map(|&[x, y, z]| nearest(if z > 0.5 { [-x, y, z] } else { [x, y, -z] }))
                .collect()
        };
        let opts = CharacterizeOptions::default();
        let mirror = |map: &[i32]| {
            let mut s = sym(SymmetryKind::Global, 0.0, None, Vote, 0.01);
            s.confidence = 0.8;
            s.map = map.to_vec();
            s
        };
        let run = |v: &mut Vec<CharacterizedSymmetry>, m: &Mesh, o: &CharacterizeOptions| {
            let why = measure_own_side(m, v, o);
            scale_by_own_side(v, o, why.as_deref());
        };
        // Both reflections are measured; only symmetry 0's confidence moves.
        let mut v = vec![mirror(&folded), mirror(&folded)];
        run(&mut v, &mesh, &opts);
        let own = v[0].own_side.expect("measured");
        assert!(own > 0.1, "{own}");
        assert_eq!(v[1].own_side, Some(own));
        assert!((v[0].confidence - 0.8 * (1.0 - own)).abs() < 1e-12);
        assert_eq!(v[1].confidence, 0.8);
        assert!(v[0].notes[0].contains("own side of the fixed curve"));
        // Off, or a turn: nothing measured, nothing noted.
        let off = CharacterizeOptions {
            own_side_probes: 0,
            ..opts.clone()
        };
        let mut v = vec![mirror(&folded)];
        run(&mut v, &mesh, &off);
        assert_eq!((v[0].own_side, v[0].confidence), (None, 0.8));
        let mut turn = vec![mirror(&folded)];
        turn[0].order = Some(4);
        run(&mut turn, &mesh, &opts);
        assert_eq!((turn[0].own_side, turn[0].confidence), (None, 0.8));
        assert!(turn[0].notes.is_empty());
        // A torus has genus 1: noted, not measured.
        let torus = shapes::torus(2.0, 0.7, 32, 16);
        let mut t = vec![mirror(
            &(0..torus.n_verts() as i32).rev().collect::<Vec<_>>(),
        )];
        run(&mut t, &torus, &opts);
        assert_eq!((t[0].own_side, t[0].confidence), (None, 0.8));
        assert!(t[0].notes[0].contains("genus is 1"), "{:?}", t[0].notes);
    }
}
