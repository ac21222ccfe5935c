//! Rotations among the global maps, and the groups they generate.
//!
//! A global map that *keeps* the orientation of the surface (see `orientation.rs`) is a
//! rotation, not a reflection; its order is the smallest `n ≥ 2` with `Tⁿ ≈ id`. An `n`-fold
//! shape (a 4-legged table, an 8-armed octopus) has `n − 1` non-trivial rotations, but the
//! vote finds a few of them at best; the rest are the powers `Tʲ` of the rotation found
//! (its functional map `Cʲ`, since `Φ C ≈ Π Φ` gives `Φ Cʲ ≈ Πʲ Φ`), appended with origin
//! [`Origin::Composition`] when they repeat no global map already there.

use super::orientation::{reversed_area_fraction, vertex_normals};
use super::symmetries::{
    agreement, defined_probes, near_fixed_fraction, whole_distortion, Origin, SymmetryKind,
    SymmetryMap, SAME_MAP, SEED_MAX_FIXED,
};
use crate::bdm::Embedding;
use crate::mesh::Mesh;

/// Largest order looked for: beyond it the composed maps' errors add up past [`RETURN`]
/// (SHREC'07's most-fold class, the octopus, is 8-fold).
pub const MAX_ORDER: u32 = 12;
/// `Tⁿ ≈ id` when the mean biharmonic distance from a probe vertex to its image under
/// `Tⁿ` is below this fraction of the diameter; the same 5 % scale at which two maps are
/// said to agree (`symmetries::NEAR`).
pub const RETURN: f64 = 0.05;
/// A map keeps the orientation when it reverses fewer than this fraction of the probe
/// triangles (the threshold ZoomOut's selection uses, `zoomout::KEEPS`: the measure is noisy
/// on thin parts, a reflection reverses 0.7–1).
/// Sensitivity: `docs/sensitivity.md` § Constants of the fmap stage.
pub const KEEPS: f64 = 0.3;

/// `a ∘ b`: `v ↦ a[b[v]]`, −1 where either is undefined, `(n_verts,)`.
pub fn compose(a: &[i32], b: &[i32]) -> Vec<i32> {
    b.iter()
        .map(|&t| if t < 0 { -1 } else { a[t as usize] })
        .collect()
}

/// `‖Tⁿ − id‖`: the mean biharmonic distance from each probe where `Tⁿ` is defined to
/// `Tⁿ(v)` (`map` followed `n` times), over the diameter; `None` when it is defined on no
/// probe. `n = 2` is the involution error, `n = 1` how far the map moves the probes.
pub fn return_error(emb: &Embedding, probes: &[u32], map: &[i32], n: u32) -> Option<f64> {
    let (mut sum, mut count) = (0.0, 0usize);
    for &v in probes {
        let mut t = v as i32;
        for _ in 0..n {
            if t < 0 {
                break;
            }
            t = map[t as usize];
        }
        if t >= 0 {
            sum += emb.dist(v as usize, t as usize);
            count += 1;
        }
    }
    (count > 0 && emb.diameter > 0.0).then(|| sum / count as f64 / emb.diameter)
}

/// How far `map` moves the probes ([`return_error`] of one step), ∞ when it is defined on none.
fn displacement(emb: &Embedding, probes: &[u32], map: &[i32]) -> f64 {
    return_error(emb, probes, map, 1).unwrap_or(f64::INFINITY)
}

/// The order of `map` as a rotation: the smallest `n` in `2..=MAX_ORDER` whose power returns
/// the probes within [`RETURN`], or `None` (a map near the identity has no order either).
pub fn rotation_order(emb: &Embedding, probes: &[u32], map: &[i32]) -> Option<u32> {
    if displacement(emb, probes, map) < RETURN {
        return None;
    }
    (2..=MAX_ORDER).find(|&n| return_error(emb, probes, map, n).is_some_and(|e| e < RETURN))
}

/// Fraction of probe triangles each map of `maps` reverses (its `reversed` field), and the
/// order of each global one that keeps the orientation (its `order`).
pub fn classify(mesh: &Mesh, emb: &Embedding, maps: &mut [SymmetryMap]) {
    use rayon::prelude::*;
    let normals = vertex_normals(mesh);
    maps.par_iter_mut().for_each(|m| {
        let probes = defined_probes(&[&m.map]);
        m.reversed = reversed_area_fraction(mesh, &normals, &m.map);
        m.order = (m.kind == SymmetryKind::Global && m.reversed < KEEPS)
            .then(|| rotation_order(emb, &probes, &m.map))
            .flatten();
    });
}

/// Global maps the closure may reach at most: an 8-fold octopus has 15 non-trivial
/// symmetries (7 rotations, 8 reflections), with room for repeats the vote left.
pub const MAX_GROUP: usize = 24;
/// Group members are global maps at most this multiple of the most isometric one's
/// distortion, and so are the compositions kept: the factor by which a seeded map may
/// exceed the voted ones (`symmetries::MAX_SEED_DISTORTION`), so that one wrong map does
/// not breed others.
pub const MEMBER_DISTORTION: f64 = 2.0;
/// The distortion [`MEMBER_DISTORTION`] multiplies is at least this: below it two maps are
/// equally isometric (the best maps of the shared data measure 0.002–0.03 on 200 probes).
pub const DISTORTION_FLOOR: f64 = 0.01;

/// `a · b`, both `(k, k)` column-major.
fn matmul(a: &[f64], b: &[f64], k: usize) -> Vec<f64> {
    let mut out = vec![0.0; k * k];
    for col in 0..k {
        for l in 0..k {
            let y = b[col * k + l];
            if y != 0.0 {
                for (o, &x) in out[col * k..(col + 1) * k].iter_mut().zip(&a[l * k..]) {
                    *o += x * y;
                }
            }
        }
    }
    out
}

/// The leading `(k, k)` block of `c`, `(kc, kc)` column-major.
fn leading(c: &[f64], kc: usize, k: usize) -> Vec<f64> {
    (0..k)
        .flat_map(|j| c[j * kc..j * kc + k].to_vec())
        .collect()
}

/// Closes the global maps under composition: every `a ∘ b` of two members (see
/// [`MEMBER_DISTORTION`]; their orientation kept or reversed on all but [`KEEPS`] of the area) that is no near-identity, repeats no global map on [`SAME_MAP`] of
/// the probes, fixes at most `SEED_MAX_FIXED` of them and is itself a member is appended (origin [`Origin::Composition`], functional
/// map `C_b C_a`, since `Φ C ≈ Π Φ` and `Π_{a∘b} = Π_b Π_a`), round after round, until
/// nothing new appears or there are [`MAX_GROUP`] global maps. The powers of a rotation
/// found by the vote are its missing turns; two mirrors give the turn between them.
pub fn close_group(mesh: &Mesh, emb: &Embedding, maps: &mut Vec<SymmetryMap>) {
    let normals = vertex_normals(mesh);
    // A member keeps or reverses the orientation clearly: a map reversing about half of the
    // surface is no isometry, and its compositions would be no better.
    let clear = |map: &[i32]| {
        let r = reversed_area_fraction(mesh, &normals, map);
        !(KEEPS..=1.0 - KEEPS).contains(&r)
    };
    let probes: Vec<u32> = {
        let n = maps.first().map_or(0, |m| m.map.len() as u32);
        super::partial::probes(&(0..n).collect::<Vec<_>>(), 200)
    };
    let dist = |map: &[i32]| whole_distortion(emb, map);
    let is_member = |m: &SymmetryMap| {
        m.kind == SymmetryKind::Global
            && displacement(emb, &probes, &m.map) >= RETURN
            && clear(&m.map)
    };
    let mut members: Vec<(usize, f64)> = (0..maps.len())
        .filter(|&i| is_member(&maps[i]))
        .map(|i| (i, dist(&maps[i].map)))
        .collect();
    let best = members
        .iter()
        .map(|m| m.1)
        .fold(f64::INFINITY, f64::min)
        .max(DISTORTION_FLOOR);
    members.retain(|m| m.1 <= MEMBER_DISTORTION * best);
    let globals = |maps: &[SymmetryMap]| {
        maps.iter()
            .filter(|m| m.kind == SymmetryKind::Global)
            .count()
    };
    let mut tried = std::collections::HashSet::new();
    loop {
        let mut added = false;
        let current = members.clone();
        for &(a, _) in &current {
            for &(b, _) in &current {
                if globals(maps) >= MAX_GROUP || !tried.insert((a, b)) {
                    continue;
                }
                let c = compose(&maps[a].map, &maps[b].map);
                if displacement(emb, &probes, &c) < RETURN {
                    continue;
                }
                let repeats = maps.iter().any(|m| {
                    m.kind == SymmetryKind::Global && agreement(emb, &m.map, &c) >= SAME_MAP
                });
                let d = dist(&c);
                // A composition fixing much of the shape is a part identity (two mirrors
                // that agree on a part), dropped as a seeded map would be.
                let part_identity = near_fixed_fraction(emb, &c) > SEED_MAX_FIXED;
                if repeats || d > MEMBER_DISTORTION * best || !clear(&c) || part_identity {
                    continue;
                }
                let k = maps[a].k.min(maps[b].k);
                let fmap = matmul(
                    &leading(&maps[b].fmap, maps[b].k, k),
                    &leading(&maps[a].fmap, maps[a].k, k),
                    k,
                );
                let note = format!(
                    "composition a ∘ b of two global maps (supports {} and {}), distortion {d:.4}",
                    maps[a].support, maps[b].support
                );
                tracing::info!("{note}");
                maps.push(SymmetryMap {
                    kind: SymmetryKind::Global,
                    origin: Origin::Composition,
                    pairs: Vec::new(),
                    support: 0,
                    fmap,
                    k,
                    map: c,
                    notes: vec![note],
                    reversed: 0.5,
                    order: None,
                });
                members.push((maps.len() - 1, d));
                added = true;
            }
        }
        if !added || globals(maps) >= MAX_GROUP {
            break;
        }
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    #[test]
    fn composition_follows_its_definition_on_maps_and_functional_maps() {
        // A 4-cycle on 4 points, undefined on the fifth.
        let r = [1, 2, 3, 0, -1];
        assert_eq!(compose(&r, &r), vec![2, 3, 0, 1, -1]);
        assert_eq!(
            compose(&r, &compose(&r, &compose(&r, &r))),
            vec![0, 1, 2, 3, -1]
        );
        // Functional maps of permutations: `C_{a∘b} = C_b C_a` for the 4-cycle and a swap.
        let k = 4;
        let fmap = |p: &[i32]| {
            // Φ = I: `Φ C = Π Φ` gives `C[v, p(v)] = 1` (row v, column p(v)).
            let mut c = vec![0.0; k * k];
            for (v, &t) in p[..k].iter().enumerate() {
                c[t as usize * k + v] = 1.0;
            }
            c
        };
        let swap = [1, 0, 2, 3, -1];
        assert_eq!(
            matmul(&fmap(&swap), &fmap(&r), k),
            fmap(&compose(&r, &swap))
        );
        assert_eq!(
            matmul(&fmap(&r), &fmap(&swap), k),
            fmap(&compose(&swap, &r))
        );
        assert_eq!(leading(&fmap(&r), k, 2), vec![0.0, 0.0, 1.0, 0.0]);
    }

    fn gcd(a: u32, b: u32) -> u32 {
        if b == 0 {
            a
        } else {
            gcd(b, a % b)
        }
    }

    /// A torus of `N_MAJOR × N_MINOR` vertices (`i · N_MINOR + j`), where rotations about
    /// its axis and mirrors are exact vertex permutations.
    pub(crate) const N_MAJOR: u32 = 48;
    pub(crate) const N_MINOR: u32 = 12;

    pub(crate) fn torus_map(f: impl Fn(u32, u32) -> (u32, u32)) -> Vec<i32> {
        (0..N_MAJOR * N_MINOR)
            .map(|v| {
                let (i, j) = f(v / N_MINOR, v % N_MINOR);
                ((i % N_MAJOR) * N_MINOR + j % N_MINOR) as i32
            })
            .collect()
    }

    pub(crate) fn global(map: Vec<i32>) -> SymmetryMap {
        SymmetryMap {
            kind: SymmetryKind::Global,
            origin: Origin::Vote,
            pairs: Vec::new(),
            support: 1,
            fmap: vec![1.0],
            k: 1,
            map,
            notes: Vec::new(),
            reversed: 0.5,
            order: None,
        }
    }

    /// The torus of [`torus_map`] and its biharmonic embedding (40 eigenpairs).
    pub(crate) fn torus_and_embedding() -> (Mesh, Embedding) {
        use crate::bdm::{biharmonic_embedding, BdmOptions};
        use crate::eigs::{eigs, EigsOptions};
        use crate::laplacian::{cotan_laplacian, LaplacianOptions};
        let mesh = crate::shapes::torus(1.0, 0.35, N_MAJOR, N_MINOR);
        let ops = cotan_laplacian(&mesh, &LaplacianOptions::default()).unwrap();
        let eopts = EigsOptions {
            k: 40,
            ..Default::default()
        };
        let spec = eigs(&ops, &eopts, faer::Par::Seq).unwrap();
        let emb = biharmonic_embedding(&spec, &BdmOptions::default()).unwrap();
        (mesh, emb)
    }

    #[test]
    fn torus_rotations_get_their_order_and_their_group_is_completed() {
        let (mesh, emb) = torus_and_embedding();
        let quarter = N_MAJOR / 4;
        let mut maps = vec![
            global(torus_map(|i, j| (i + quarter, j))),
            // The mirror z ↦ −z and the mirror y ↦ −y: orientation reversed, no order.
            global(torus_map(|i, j| (i, N_MINOR - j))),
            global(torus_map(|i, j| (N_MAJOR - i, j))),
            // A sixth of a turn, and the identity (no order).
            global(torus_map(|i, j| (i + N_MAJOR / 6, j))),
            global(torus_map(|i, j| (i, j))),
            // The mirror z ↦ −z on half of the torus, the identity on the other: an
            // involution reversing half of the area, so no rotation (and no member).
            global(torus_map(|i, j| {
                if i < N_MAJOR / 2 {
                    (i, N_MINOR - j)
                } else {
                    (i, j)
                }
            })),
        ];
        classify(&mesh, &emb, &mut maps);
        let got: Vec<(bool, Option<u32>)> =
            maps.iter().map(|m| (m.reversed > 0.7, m.order)).collect();
        assert_eq!(
            got,
            [
                (false, Some(4)),
                (true, None),
                (true, None),
                (false, Some(6)),
                (false, None),
                (false, None)
            ]
        );
        let half = maps[5].reversed;
        assert!((0.4..0.6).contains(&half), "half a mirror reverses {half}");
        close_group(&mesh, &emb, &mut maps);
        classify(&mesh, &emb, &mut maps);
        // The group of the torus is generated by turns `(i + s, j)` and the mirrors
        // `(s − i, j)`, `(i, −j)`: every composition is a turn, a flip `(s − i, −j)` (a half
        // turn about a horizontal axis, orientation kept), or a mirror `(s − i, j)` or
        // `(i + s, −j)`, with `s` a multiple of 1/12 turn (the generators' steps 12, 8, 0).
        let step = N_MAJOR / 12;
        let n = N_MINOR;
        for m in &maps[6..] {
            let family = (0..N_MAJOR).find_map(|s| {
                let f = |g: &dyn Fn(u32, u32) -> (u32, u32)| m.map == torus_map(g);
                if f(&|i, j| (i + s, j)) {
                    Some(("turn", s, false, Some(N_MAJOR / gcd(N_MAJOR, s))))
                } else if f(&|i, j| (s + N_MAJOR - i, n - j)) {
                    Some(("flip", s, false, Some(2)))
                } else if f(&|i, j| (s + N_MAJOR - i, j)) || f(&|i, j| (i + s, n - j)) {
                    Some(("mirror", s, true, None))
                } else {
                    None
                }
            });
            let (what, s, reversed, order) = family.expect("a composition is in the group");
            assert_eq!(s % step, 0, "{what} by {s}");
            assert_eq!(
                (m.reversed > 0.7, m.order),
                (reversed, order),
                "{what} by {s}"
            );
            assert!(what != "turn" || s != 0, "the identity is no member");
        }
        assert_eq!(maps.len(), MAX_GROUP, "the closure stops at MAX_GROUP maps");
        // No composition repeats another.
        for (a, m) in maps.iter().enumerate() {
            assert!(
                maps[a + 1..].iter().all(|o| o.map != m.map),
                "map {a} repeated"
            );
        }
        assert!(maps[6..].iter().all(|m| m.origin == Origin::Composition));
    }
}
