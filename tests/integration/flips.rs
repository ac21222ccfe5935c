//! A limb flipped onto itself, mended from flipped starts (`stages/src/fmap/flip.rs`,
//! `fmap.zoomout.flip_own_side`), on the one shared shape whose maps need it.

use crate::accuracy::{maps_and_notes, run_with_zoomout, same_maps};
use crate::support::data_dir;

/// The seeded mirror of `out`'s item (origin "extrinsic"): its own-side share and distortion.
fn seeded_mirror(out: &std::path::Path, item: &str) -> (f64, f64) {
    let s = seeded(out, item);
    (
        s["own_side"]
            .as_f64()
            .expect("measured: a reflection of a genus-0 mesh"),
        s["distortion"].as_f64().unwrap(),
    )
}

/// The entry of `out`'s item's mirror seeded by a plane in space (origin "extrinsic").
fn seeded(out: &std::path::Path, item: &str) -> serde_json::Value {
    let doc: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join(item).join("symmetries.json")).unwrap())
            .unwrap();
    doc["symmetries"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["origin"] == "extrinsic")
        .expect("a mirror seeded by a plane in space")
        .clone()
}

/// The map file of `out`'s item's seeded mirror.
fn seeded_map(out: &std::path::Path, item: &str) -> Vec<u8> {
    let id = seeded(out, item)["id"].as_u64().unwrap();
    std::fs::read(out.join(item).join(format!("symmetry-{id}.map"))).unwrap()
}

/// SHREC'07 teddy 177: the mirror seeded by a plane in space refines to a map that leaves about
/// half its probes on their own side of its fixed curve. A start with one low mode's sign
/// flipped gives a map that takes them across, at most `flip_distortion` × as distorted, and
/// it is taken; with `flip_own_side: 0.0` (off) nothing is tried. Symmetry 0, the voted mirror
/// (own side 0), is the same map either way. When another start's map replaced the chosen
/// one's (`least_torn`), the flipped starts are that start's.
#[test]
fn shrec07_teddy_177_seeded_mirror_that_leaves_half_its_probes_is_mended_by_a_flipped_start() {
    let Some(data) = data_dir("shrec07 teddy 177") else {
        return;
    };
    let mesh = data.join("shrec07_watertight/meshes/177.off");
    let on = run_with_zoomout(&mesh, "teddy177-flip-on", "flip_own_side: 0.4");
    let off = run_with_zoomout(&mesh, "teddy177-flip-off", "flip_own_side: 0.0");
    let (maps_on, notes_on) = maps_and_notes(&on, "177");
    let (maps_off, notes_off) = maps_and_notes(&off, "177");
    let (own_on, d_on) = seeded_mirror(&on, "177");
    let (own_off, d_off) = seeded_mirror(&off, "177");
    eprintln!(
        "teddy 177's seeded mirror: own side {own_off:.2} → {own_on:.2}, distortion \
         {d_off:.4} → {d_on:.4}"
    );
    assert!(notes_on.contains("negated taken instead"), "{notes_on}");
    assert!(!notes_off.contains("flipped starts"), "{notes_off}");
    assert!(
        own_off > 0.4,
        "the kept map leaves {own_off} on their own side"
    );
    assert!(own_on <= 0.5 * own_off, "{own_on} against {own_off}");
    assert!(d_on <= 3.0 * d_off, "distortion {d_on} against {d_off}");
    same_maps("teddy 177's symmetry 0", &maps_on[..1], &maps_off[..1]);

    // The flipped starts negate the `C` of the start the kept map was refined from. Forced:
    // with `k_init: [8, 20]` and no switch margin the selection chooses 20; its map tears, and
    // 8's tears less and is less distorted (`tear_distortion: 1.0`), so `least_torn` keeps 8's,
    // which leaves half its probes on their own side as in the default run. Flipped from 8's
    // `C`, the seeded mirror is mended to the default run's map; from 20's (fmap v23) it was
    // not reported at all.
    let forced = run_with_zoomout(
        &mesh,
        "teddy177-flip-after-tear",
        "k_init: [8, 20], switch_margin: 0.0, tear_distortion: 1.0",
    );
    let (_, notes_forced) = maps_and_notes(&forced, "177");
    for said in [
        "chose k_init 20",
        "k_init 8 taken instead",
        "flipped starts from k_init 8's C",
    ] {
        assert!(
            notes_forced.contains(said),
            "{said:?} not in {notes_forced}"
        );
    }
    assert_eq!(
        seeded_map(&forced, "177"),
        seeded_map(&on, "177"),
        "teddy 177's seeded mirror mended from the start least_torn kept"
    );
}
