//! A limb flipped onto itself, mended from flipped starts. A reflection's map that sends a limb
//! onto itself, mirrored, leaves that limb's points on their own side of its fixed curve, where
//! a mirror takes every part across (`characterize/own_side.rs`). Its `C` is near diagonal in
//! the low modes, ±1 on each, and the flipped limb is a wrong sign on a mode that lives there.
//!
//! So when a refined reflection of a genus-0 mesh leaves more than `zoomout.flip_own_side` of
//! its probes on their own side, the `C` at size [`FLIP_SIZE`] of the start it was refined from
//! (the chosen one, or the one `start.rs`'s `least_torn` took instead) is run again from
//! the samples with each of modes 1 … `FLIP_SIZE − 1` negated in turn. An alternative whose
//! samples' map reverses the orientation is refined, and one is taken by [`pick`]: it must
//! leave at most [`FLIP_GAIN`] of the kept map's share on their own side and be at most
//! `zoomout.flip_distortion` × as distorted. Measured on held-out TOSCA cat10 (a leg flipped
//! onto itself: mode 4's start crosses, tears less and is less distorted) and on SHREC'07
//! bearings and four-legged animals (`docs/sensitivity.md` § Flipped limbs).

use super::dense::{refine, Refine};
use super::orient::Orient;
use super::orientation::{reversed_area_fraction, reversed_fraction};
use super::symmetries::whole_distortion;
use super::zoomout::{zoomout_on_samples, DenseMap, PairSense, REVERSES};
use crate::characterize::{own_side_on, CharacterizeOptions, OwnSideMesh};

/// Size of the flipped starts: 8, the smallest default `k_init`, the start the selection
/// prefers (`ZoomOutOptions::switch_margin`); its modes 1–7 are the ones whose signs a
/// reflection's start sets. Not varied (`docs/sensitivity.md` § Flipped limbs).
pub(super) const FLIP_SIZE: usize = 8;

/// An alternative is taken only when it leaves at most this fraction of the kept map's
/// own-side share: half, a clear gain, as [`super::zoomout::TEAR_GAIN`] for tears. At 0.25
/// (×0.5) a held-out four-legged animal is not mended; at 1 (×2) starts that leave nearly as
/// many behind replace two correct held-out maps (`docs/sensitivity.md` § Flipped limbs).
pub(super) const FLIP_GAIN: f64 = 0.5;

/// The own-side share of a dense map (`(n_verts,)`), when it can be read, with `characterize`'s
/// default probes, distance from the fixed curve and merge (`own_side_probes`, `own_side_far`,
/// `own_side_merge`), so that the share the rule reads is the one `symmetries.json` reports.
fn own_of(mesh: &OwnSideMesh<'_>, map: &[i32]) -> Option<f64> {
    let c = CharacterizeOptions::default();
    own_side_on(
        mesh,
        map,
        c.own_side_probes,
        c.own_side_far,
        c.own_side_merge,
    )
    .map(|o| o.own_side)
}

fn signed(map: &[u32]) -> Vec<i32> {
    map.iter().map(|&t| t as i32).collect()
}

/// The index of the alternative to take, of `alts` (own-side share, distortion): the one with
/// the least share, then the least distortion, among those leaving at most [`FLIP_GAIN`] ×
/// `own0` on their own side and at most `max_distortion` × `d0` distorted; `None` when none
/// qualifies.
pub(super) fn pick(own0: f64, d0: f64, alts: &[(f64, f64)], max_distortion: f64) -> Option<usize> {
    alts.iter()
        .enumerate()
        .filter(|(_, &(own, d))| own <= FLIP_GAIN * own0 && d <= max_distortion * d0)
        .min_by(|(_, a), (_, b)| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)))
        .map(|(i, _)| i)
}

/// The start a dense map was refined from: the chosen one, or the one `start.rs`'s
/// `least_torn` took instead.
pub(super) struct Origin {
    /// Its `C` on the samples, `(k, k)`, column-major.
    pub c: Vec<f64>,
    /// The size of `c`.
    pub k: usize,
    /// Its `k_init` (for the notes).
    pub k_init: usize,
}

/// `out`, or the map of a flipped start ([`FLIP_SIZE`]) when `out`, a reflection of a mesh of
/// `genus` 0 refined from `from`, leaves more than `zoomout.flip_own_side` of its probes on
/// their own side (0: off). The flipped starts negate modes of `from.c`. The alternatives run
/// on the samples up to `k_sel`. What was done is appended to `notes`.
pub(super) fn unflip(
    ctx: &Refine<'_>,
    out: DenseMap,
    from: Origin,
    k_sel: usize,
    genus: Option<i64>,
    notes: &mut Vec<String>,
) -> DenseMap {
    let opts = ctx.opts;
    if opts.flip_own_side <= 0.0 || ctx.sense != PairSense::Swap || from.k < FLIP_SIZE {
        return out;
    }
    let Some((normals, tri)) = ctx.triangles else {
        return out;
    };
    let m0 = signed(&out.map);
    // A reflection as `characterize` reads it (`choice.rs`, `is_reflection`), of a genus-0
    // mesh (the premise of the measure: a fixed curve that separates the halves).
    if genus != Some(0) || reversed_area_fraction(ctx.mesh, normals, &m0) < 0.5 {
        return out;
    }
    // The edge graph and lengths, once for the kept map and every alternative.
    let own_mesh = OwnSideMesh::new(ctx.mesh);
    let Some(own0) = own_of(&own_mesh, &m0).filter(|&o| o > opts.flip_own_side) else {
        return out;
    };
    let d0 = whole_distortion(ctx.emb, &m0);
    let term = ctx.ops.map(|t| (t, opts.orient, Orient::Reverses));
    let mut tried = Vec::new();
    let mut maps = Vec::new();
    let mut alts = Vec::new();
    let step = opts.step.max(1);
    for mode in 1..FLIP_SIZE {
        // `C` at size 8 with row `mode` negated: that mode's image changes sign.
        let c8: Vec<f64> = (0..FLIP_SIZE * FLIP_SIZE)
            .map(|i| {
                let (row, col) = (i % FLIP_SIZE, i / FLIP_SIZE);
                let sign = if row == mode { -1.0 } else { 1.0 };
                sign * from.c[col * from.k + row]
            })
            .collect();
        let cand = zoomout_on_samples(
            ctx.spec,
            ctx.emb,
            ctx.samples,
            ctx.pairs,
            ctx.sense,
            c8,
            FLIP_SIZE,
            k_sel,
            step,
            term,
        );
        let reversed = reversed_fraction(ctx.mesh, normals, ctx.samples, tri, &cand.t_s);
        if reversed <= REVERSES {
            tried.push(format!("mode {mode} keeps the orientation ({reversed:.2})"));
            continue;
        }
        let map = refine(ctx, cand, k_sel, &mut Vec::new());
        let m = signed(&map.map);
        let Some(own) = own_of(&own_mesh, &m) else {
            tried.push(format!("mode {mode}: own side not measured"));
            continue;
        };
        let d = whole_distortion(ctx.emb, &m);
        tried.push(format!("mode {mode}: own side {own:.2}, distortion {d:.4}"));
        maps.push((mode, map));
        alts.push((own, d));
    }
    notes.push(format!(
        "the map leaves {own0:.2} of its probes on their own side (above flip_own_side {}), \
         distortion {d0:.4}; flipped starts from k_init {}'s C: {}",
        opts.flip_own_side,
        from.k_init,
        tried.join(", ")
    ));
    let Some(i) = pick(own0, d0, &alts, opts.flip_distortion) else {
        return out;
    };
    let (mode, map) = maps.swap_remove(i);
    notes.push(format!(
        "mode {mode} negated taken instead: its map leaves {:.2} on their own side, distortion \
         {:.4} (flip_distortion {} × the kept map's at most)",
        alts[i].0, alts[i].1, opts.flip_distortion
    ));
    tracing::info!(
        mode,
        own0,
        own = alts[i].0,
        "a flipped limb mended from a flipped start"
    );
    map
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pick_takes_the_least_own_side_within_both_bounds_then_the_least_distorted() {
        let (own0, d0) = (0.6, 0.02);
        // Not half the kept share (0.31 > 0.3), too distorted (0.031 > 1.5 × 0.02), then two
        // that cross alike: the less distorted one of them.
        let alts = [
            (0.31, 0.01),
            (0.0, 0.031),
            (0.1, 0.025),
            (0.1, 0.021),
            (0.2, 0.01),
        ];
        assert_eq!(pick(own0, d0, &alts, 1.5), Some(3));
        // At the bound exactly, both tests hold.
        assert_eq!(pick(own0, d0, &[(0.3, 0.03)], 1.5), Some(0));
        // A looser distortion bound lets the one that crosses entirely in.
        assert_eq!(pick(own0, d0, &alts, 2.0), Some(1));
        assert_eq!(pick(own0, d0, &alts[..1], 1.5), None);
        assert_eq!(pick(own0, d0, &[], 1.5), None);
    }
}
