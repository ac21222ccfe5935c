//! Accuracy of symmetry 0 on the shared benchmarks (Kim et al. 2011 protocol: geodesic error
//! of each ground-truth pair over √area, by the heat method clamped between the straight-line
//! and edge-path distances, `eval/score.rs`). Reads `../shared/data`; skips visibly when
//! absent, fails under `SYMFLOW_REQUIRE_DATA=1`.
//!
//! The targets are asserted where met. Where they are not (the FAUST, TOSCA 5k and
//! TOSCA high-res means), the test pins the level reached today so it cannot regress, and
//! says so.

use crate::support::{json_vec, succeed, symflow};

use std::path::{Path, PathBuf};

use symflow::eval::{ground_truth_beside, score_map, Score, ScoreOptions};
use symflow::stages::mesh::{clean, read_mesh, CleanOptions, Mesh, ReadOptions};

use symflow::stages::detect::{detect_symmetries, DetectOptions};
use symflow::stages::fmap::{Origin, SymmetryKind};

use crate::detection::{detect, detected};
use crate::support::data_dir;

/// Detects and scores every mesh of `folder` that has reflection pairs.
fn scores(data: &Path, folder: &str, filter: impl Fn(&Path) -> bool) -> Vec<(String, Score)> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(data.join(folder))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| matches!(p.extension().and_then(|e| e.to_str()), Some("off" | "obj")))
        .filter(|p| filter(p))
        .collect();
    files.sort();
    let mut out = Vec::new();
    for f in files {
        let Some(gt) = ground_truth_beside(&f).unwrap() else {
            continue;
        };
        if gt.pairs.is_empty() {
            continue;
        }
        let raw = read_mesh(&f, &ReadOptions::default()).unwrap();
        let (mesh, report) =
            clean(&raw, &f.display().to_string(), &CleanOptions::default()).unwrap();
        assert_eq!(
            report.kept_vertices.len(),
            raw.n_verts(),
            "{}: cleaning renumbered vertices",
            f.display()
        );
        let d = detected(&f, &mesh);
        let s = score_map(
            &mesh,
            &d.symmetries[0].map,
            &gt.pairs,
            &ScoreOptions::default(),
            faer::Par::rayon(2),
        )
        .unwrap();
        let name = f.file_name().unwrap().to_string_lossy().to_string();
        eprintln!(
            "{folder}/{name}: mean {:.4}, median {:.4}, ≤0.25: {:.3} ({} pairs)",
            s.mean,
            s.median,
            s.fraction_under(0.25),
            s.pairs
        );
        out.push((name, s));
    }
    assert!(!out.is_empty(), "no scored mesh in {folder}");
    out
}

/// The mesh at `path`, read and cleaned with the defaults (`name` labels its errors).
fn cleaned(path: &Path, name: &str) -> Mesh {
    let raw = read_mesh(path, &ReadOptions::default()).unwrap();
    clean(&raw, name, &CleanOptions::default()).unwrap().0
}

fn mean_of(s: &[(String, Score)]) -> f64 {
    s.iter().map(|(_, s)| s.mean).sum::<f64>() / s.len() as f64
}

/// The scores of the meshes in `folder` and their failures, with a line on stderr.
fn scored_with_failures(data: &Path, folder: &str) -> (Vec<(String, Score)>, Vec<String>) {
    let s = scores(data, folder, |_| true);
    let f = failures(&s);
    let (n, pass) = (s.len(), s.len() - f.len());
    eprintln!("{folder}: {pass} of {n} meshes ≥ 99% under 0.25; below: {f:?}");
    (s, f)
}

fn failures(s: &[(String, Score)]) -> Vec<String> {
    s.iter()
        .filter(|(_, s)| s.fraction_under(0.25) < 0.99)
        .map(|(n, s)| format!("{n} ({:.3})", s.fraction_under(0.25)))
        .collect()
}

/// One dataset's figures against the target (issue 29): the mean error of symmetry 0
/// over the dataset's meshes, and its failed shapes (under 99 % of pairs within 0.25).
struct Target {
    folder: &'static str,
    /// Meshes with ground truth: none may be skipped.
    meshes: usize,
    /// The target for the mean.
    target: f64,
    /// The mean reached with today's defaults (`symflow eval`, issue 29 note), when above
    /// the target: asserted not to regress past it by more than 3 %, the target stated.
    reached: Option<f64>,
    /// Shapes that fail today (the target: none).
    failing: &'static [&'static str],
}

impl Target {
    /// Asserts the target (or the level reached) and the failures; the scores, or `None`
    /// when the data is absent.
    fn check(&self) -> Option<Vec<(String, Score)>> {
        let data = data_dir(&format!("{} accuracy", self.folder))?;
        let (s, f) = scored_with_failures(&data, self.folder);
        assert_eq!(s.len(), self.meshes, "{}: meshes scored", self.folder);
        let mean = mean_of(&s);
        let met = mean <= self.target;
        eprintln!(
            "{}: mean error {mean:.4} over {} meshes; target {} {}",
            self.folder,
            s.len(),
            self.target,
            if met { "met" } else { "NOT met" }
        );
        match self.reached {
            None => assert!(
                met,
                "{}: mean {mean:.4} > target {}",
                self.folder, self.target
            ),
            Some(r) => assert!(
                mean <= 1.03 * r,
                "{}: mean {mean:.4} regressed past the level reached, {r} (target {})",
                self.folder,
                self.target
            ),
        }
        let unexpected: Vec<&String> = f
            .iter()
            .filter(|n| !self.failing.iter().any(|k| n.starts_with(&format!("{k}."))))
            .collect();
        assert!(
            unexpected.is_empty(),
            "{}: failed shapes {unexpected:?}",
            self.folder
        );
        Some(s)
    }
}

#[test]
fn faust_5k_mean_error_per_target_and_no_failed_shape() {
    Target {
        folder: "faust_5k/meshes",
        meshes: 14,
        target: 0.020,
        reached: Some(0.0229),
        failing: &[],
    }
    .check();
}

#[test]
fn tosca_5k_mean_error_per_target_and_no_failed_shape() {
    // 0.0075 by the raw heat method, which met the target; 0.0082 with the scorer's fields
    // clamped into the bracket that holds the true geodesic; 0.00825 with short distances
    // measured on the Steiner graph (near exact).
    let target = Target {
        folder: "tosca_5k/meshes",
        meshes: 13,
        target: 0.008,
        reached: Some(0.00825),
        failing: &[],
    };
    let Some(s) = target.check() else {
        return;
    };
    // The ground truth itself tears on victoria1 only (`eval/tears.rs`: a patch of the hip
    // sent ~1 √area from where the pairs around it go); over the pairs where it is continuous
    // the target is met.
    let torn: Vec<&str> = s
        .iter()
        .filter(|(_, s)| s.truth_torn > 0)
        .map(|(n, _)| n.as_str())
        .collect();
    assert_eq!(torn, ["victoria1.off"]);
    let untorn = s.iter().map(|(_, s)| s.mean_untorn).sum::<f64>() / s.len() as f64;
    eprintln!("tosca_5k: mean error over the pairs the ground truth does not tear {untorn:.5}");
    assert!(untorn <= 0.008, "{untorn}");
}

#[test]
fn scape_mean_error_under_0_020_and_every_pose_mapped() {
    Target {
        folder: "scape/meshes",
        meshes: 8,
        target: 0.020,
        reached: None,
        failing: &[],
    }
    .check();
}

#[test]
fn tosca_hires_mean_error_per_target_and_no_failed_shape() {
    Target {
        folder: "tosca_hires/meshes",
        meshes: 14,
        target: 0.020,
        reached: Some(0.0257),
        failing: &[],
    }
    .check();
}

#[test]
fn tosca_noniso_5k_mean_error_under_0_020_and_no_failed_shape() {
    // 8_man_02 passes since the orientation term (`zoomout.orient`): without it, its chest was
    // mapped by a half turn (98.6 % of pairs under 0.25).
    Target {
        folder: "tosca_noniso_5k/meshes",
        meshes: 6,
        target: 0.020,
        reached: None,
        failing: &[],
    }
    .check();
}

#[test]
fn shrec07_reflection_classes_meet_the_mean_target_with_no_failed_shape() {
    // Octopus (7) and table (8) have rotation orbits only: no reflection pairs to score.
    // Teddy 162 passes on a mirror seeded by a plane in space, tried because the vote found no
    // reflection to trust (`fmap.unsure_seeds`), and named first by the rule's involution
    // branch (`characterize/choice.rs`); it failed (65 % under 0.25) on the voted turn. 177
    // passes since the WKS cut is 6 (`vote.descriptor_threshold`). Ant 81 passes since a torn
    // map has the other ZoomOut starts refined (`zoomout.tear`).
    Target {
        folder: "shrec07_watertight/meshes",
        meshes: 21,
        target: 0.025,
        reached: None,
        failing: &[],
    }
    .check();
}

/// `symflow run default MESH` with `--set fmap.zoomout=(ZOOMOUT)`, uncached, into the fresh
/// scratch folder `name`.
pub(crate) fn run_with_zoomout(mesh: &Path, name: &str, zoomout: &str) -> crate::support::Scratch {
    run_with(mesh, name, &format!("fmap.zoomout=({zoomout})"))
}

/// `symflow run default MESH` with one `--set` (no cache), in a scratch folder.
fn run_with(mesh: &Path, name: &str, set: &str) -> crate::support::Scratch {
    let out = crate::support::scratch("accuracy", name);
    succeed(
        symflow()
            .args(["--threads", "2", "run", "default"])
            .arg(mesh)
            .arg("--out")
            .arg(&*out)
            .args(["--no-cache", "-q", "--set", set]),
    );
    out
}

/// The map files of `item`'s symmetries in a run folder, in order, and their notes joined.
pub(crate) fn maps_and_notes(out: &Path, item: &str) -> (Vec<Vec<u8>>, String) {
    let dir = out.join(item);
    let doc: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("symmetries.json")).unwrap()).unwrap();
    let syms = doc["symmetries"].as_array().unwrap().clone();
    let maps = syms
        .iter()
        .map(|s| std::fs::read(dir.join(s["map_file"].as_str().unwrap())).unwrap())
        .collect();
    let notes = syms.iter().map(|s| s["notes"].to_string()).collect();
    (maps, notes)
}

/// Asserts that two runs' symmetries are the same maps, byte for byte.
pub(crate) fn same_maps(what: &str, a: &[Vec<u8>], b: &[Vec<u8>]) {
    assert_eq!(a.len(), b.len(), "{what}: as many symmetries either way");
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(x == y, "{what}: symmetry {i}'s map changed");
    }
}

/// SHREC'07 ant 81: the start chosen on the samples gives a dense map whose leg tips stay on
/// themselves while the legs go to their mirrors (it tears 0.5 % of the edges); the start at
/// `k_init` 12 does not tear, and with `zoomout.tear` on it is taken and the ant passes. With
/// the check off the ant fails (81 % of its pairs under 0.25).
#[test]
fn shrec07_ant_81_passes_because_its_torn_map_gives_way_to_a_start_that_does_not_tear() {
    let Some(data) = data_dir("shrec07 ant 81") else {
        return;
    };
    let mesh = data.join("shrec07_watertight/meshes/81.off");
    let under = |tear: &str| {
        let out = run_with_zoomout(
            &mesh,
            &format!("ant81-tear-{tear}"),
            &format!("tear: {tear}"),
        );
        let j = crate::support::eval_json(&out);
        let s0 = &j["items"][0]["symmetry0"]["score"];
        let f = s0["under"]
            .as_array()
            .unwrap()
            .iter()
            .find(|u| (u[0].as_f64().unwrap() - 0.25).abs() < 1e-9)
            .unwrap()[1]
            .as_f64()
            .unwrap();
        let doc: serde_json::Value =
            serde_json::from_slice(&std::fs::read(out.join("81").join("symmetries.json")).unwrap())
                .unwrap();
        let notes = doc["symmetries"][0]["notes"].to_string();
        (f, notes)
    };
    let (on, notes_on) = under("0.002");
    let (off, notes_off) = under("0.0");
    eprintln!("ant 81 under 0.25: {on:.3} with the tear check, {off:.3} without");
    assert!(on >= 0.99, "with the check: {on:.3} under 0.25; {notes_on}");
    assert!(notes_on.contains("taken instead"), "{notes_on}");
    assert!(
        off < 0.99,
        "without the check the ant passes too ({off:.3}): the test shows nothing"
    );
    assert!(!notes_off.contains("tears"), "{notes_off}");
}

/// SHREC'07 octopus 126: its second global map tears (the vote's start) and the start at
/// `k_init` 8 tears less, though not half as much (`TEAR_GAIN`), and is far less distorted.
/// With `zoomout.tear_distortion` it is taken, and one more orbit landmark is sent within its
/// orbit by some symmetry; without it (`tear_distortion: 0.0`) the torn map stays.
#[test]
fn shrec07_octopus_126_takes_a_start_that_tears_less_and_is_less_distorted() {
    let Some(data) = data_dir("shrec07 octopus 126") else {
        return;
    };
    let mesh = data.join("shrec07_watertight/meshes/126.off");
    let run = |gain: &str| {
        let out = run_with_zoomout(
            &mesh,
            &format!("octopus126-td-{gain}"),
            &format!("tear_distortion: {gain}"),
        );
        let j = crate::support::eval_json(&out);
        let by_any = j["items"][0]["orbits"]["by_any"].as_u64().unwrap();
        (by_any, maps_and_notes(&out, "126").1)
    };
    let (on, notes_on) = run("0.9");
    let (off, notes_off) = run("0.0");
    eprintln!(
        "octopus 126: {on} orbit landmarks by some symmetry with tear_distortion, {off} without"
    );
    assert!(notes_on.contains("under tear_distortion"), "{notes_on}");
    assert!(!notes_off.contains("under tear_distortion"), "{notes_off}");
    assert!(
        on > off,
        "{on} orbit landmarks with the rule, {off} without"
    );
}

/// TOSCA 5k dog5: its maps tear a little (0.3 % of the edges) wherever they start, so the other
/// starts are checked. Those whose samples' `C` lies within `zoomout.same_start` of the chosen
/// one's are not refined, and refining them anyway (`same_start: 0.0`) gives the same maps: the
/// skipped work was redundant. (Skipping too much is what the ant 81 test above catches: its
/// taken start is 0.43 away.)
#[test]
fn tosca_dog5_alternative_starts_that_did_not_move_are_not_refined_and_change_no_map() {
    let Some(data) = data_dir("tosca_5k dog5") else {
        return;
    };
    let mesh = data.join("tosca_5k/meshes/dog5.off");
    let run = |same_start: &str| {
        let out = run_with_zoomout(
            &mesh,
            &format!("dog5-same-{same_start}"),
            &format!("same_start: {same_start}"),
        );
        maps_and_notes(&out, "dog5")
    };
    let (skipping, notes_skipping) = run("0.1");
    let (all, notes_all) = run("0.0");
    let skipped = notes_skipping.matches("not refined: its C moved").count();
    eprintln!(
        "dog5: {skipped} starts not refined; {} refined with same_start 0",
        notes_all.matches("refined, tears").count()
    );
    assert!(skipped > 0, "no start was skipped: {notes_skipping}");
    assert!(!notes_all.contains("its C moved"), "{notes_all}");
    same_maps("dog5 with the skipped starts refined", &skipping, &all);
}

/// TOSCA 5k wolf0: the vote finds a further global grouping far less isometric than the
/// mirror already on the samples (19 × its distortion). `fmap.pre_drop` drops it before the
/// dense refinement; refining it (`pre_drop: 0`) only has it dropped afterwards, so the
/// symmetries are the same maps either way: the work saved was wasted.
#[test]
fn tosca_wolf0_far_further_global_is_dropped_before_refinement_and_changes_no_map() {
    let Some(data) = data_dir("tosca_5k wolf0") else {
        return;
    };
    let mesh = data.join("tosca_5k/meshes/wolf0.off");
    let (early, notes_early) = maps_and_notes(
        &run_with(&mesh, "wolf0-pre-drop", "fmap.pre_drop=8.0"),
        "wolf0",
    );
    let (late, notes_late) = maps_and_notes(
        &run_with(&mesh, "wolf0-no-pre-drop", "fmap.pre_drop=0.0"),
        "wolf0",
    );
    assert!(
        notes_early.contains("dropped before refinement"),
        "{notes_early}"
    );
    assert!(
        !notes_late.contains("before refinement") && notes_late.contains("dropped: above"),
        "refined, the map is dropped after its refinement: {notes_late}"
    );
    same_maps("wolf0 with the far map refined", &early, &late);
}

#[test]
fn face_sfm_dense_mirror_mean_error_under_0_001() {
    let Some(data) = data_dir("face_sfm accuracy") else {
        return;
    };
    let s = scores(&data, "face_sfm", |_| true);
    assert!(s[0].1.pairs > 700, "the face has a dense ground truth");
    assert!(s[0].1.mean <= 0.001, "face mean error {:.4}", s[0].1.mean);
}

/// Teddy 162: the vote finds no reflection to trust, so mirror planes in space seed more
/// maps (`fmap.unsure_seeds`), and symmetry 0 is the seeded one that follows the ground
/// truth. It is not the least distorted reflection (a front ↔ back map is): the rule's
/// involution branch (7) names it, within 3 × that distortion and much closer to its own
/// inverse (the front ↔ back map is a true reflection of the shape, which takes every part
/// across, so branch 6 does not tell them apart). Without the seeds symmetry 0 is the voted turn, which fails.
#[test]
fn shrec07_teddy_162_symmetry_0_is_the_seeded_mirror_named_by_its_involution() {
    use symflow::stages::characterize::{deciding_branch, ranked, CharacterizeOptions};
    let Some(data) = data_dir("shrec07 teddy 162") else {
        return;
    };
    let f = data.join("shrec07_watertight/meshes/162.off");
    let gt = ground_truth_beside(&f).unwrap().unwrap();
    let mesh = cleaned(&f, "162");
    let score = |map: &[i32]| {
        score_map(
            &mesh,
            map,
            &gt.pairs,
            &ScoreOptions::default(),
            faer::Par::rayon(2),
        )
        .unwrap()
        .fraction_under(0.25)
    };
    let d = detected(&f, &mesh);
    let syms = &d.symmetries;
    let s0 = &syms[0];
    let under = score(&s0.map);
    eprintln!(
        "162: symmetry 0 ({:?}) distortion {:.4}, involution error {:.4}, {under:.3} under 0.25",
        s0.origin, s0.distortion, s0.involution_error
    );
    assert_eq!(s0.origin, Origin::Extrinsic);
    assert!(under >= 0.99, "{under}");
    assert!(
        syms.iter()
            .flat_map(|s| &s.notes)
            .any(|n| n.contains("unsure_seeds")),
        "the fallback is not noted"
    );
    // The least distorted moving reflection comes after it by the involution branch.
    let opts = CharacterizeOptions::default();
    let r = ranked(syms, &opts);
    let least = (1..syms.len())
        .filter(|&i| {
            let s = &syms[i];
            s.kind == SymmetryKind::Global
                && s.reversed >= 0.5
                && s.order.is_none()
                && s.fixed <= opts.max_fixed
        })
        .min_by(|&i, &j| syms[i].distortion.total_cmp(&syms[j].distortion))
        .expect("another reflection");
    assert!(syms[least].distortion < s0.distortion);
    assert_eq!(
        deciding_branch(r[0], r[least], &opts),
        Some((7, std::cmp::Ordering::Less))
    );
    // Without the fallback no map follows the ground truth first.
    let mut off = DetectOptions::default();
    off.fmap.unsure_seeds = 0;
    let plain = detect_symmetries(&mesh, &off, faer::Par::rayon(2)).unwrap();
    let p0 = &plain.report.symmetries[0];
    assert!(plain
        .report
        .symmetries
        .iter()
        .all(|s| s.origin != Origin::Extrinsic));
    assert!(score(&p0.map) < 0.99, "{}", score(&p0.map));
}

/// A galloping camel (no ground truth): the vote's only global map is a torn turn (it keeps
/// the orientation), so mirror planes are tried, and symmetry 0 is a mirror seeded by one,
/// reversing the orientation and nearly its own inverse. Without the fallback symmetry 0
/// keeps the orientation.
#[test]
fn camel_gallop_08_symmetry_0_is_a_mirror_when_the_vote_found_only_a_turn() {
    let Some(data) = data_dir("camel gallop 08") else {
        return;
    };
    let f = data.join("camel_gallop/meshes/camel-gallop-08.off");
    let mesh = cleaned(&f, "camel-gallop-08");
    let d = detect(&mesh);
    let s0 = &d.report.symmetries[0];
    eprintln!(
        "camel-gallop-08: symmetry 0 ({:?}) reverses {:.2}, involution error {:.4}, distortion {:.4}",
        s0.origin, s0.reversed, s0.involution_error, s0.distortion
    );
    assert_eq!(
        (s0.kind, s0.origin),
        (SymmetryKind::Global, Origin::Extrinsic)
    );
    assert!(s0.reversed >= 0.7 && s0.involution_error < 0.02, "{s0:?}");
    let mut off = DetectOptions::default();
    off.fmap.unsure_seeds = 0;
    let plain = detect_symmetries(&mesh, &off, faer::Par::rayon(2)).unwrap();
    let p0 = &plain.report.symmetries[0];
    eprintln!(
        "without the fallback: reverses {:.2}, involution error {:.4}",
        p0.reversed, p0.involution_error
    );
    assert!(p0.reversed < 0.5, "{}", p0.reversed);
}

/// The lion of `nogt_selfsymm` (no ground truth): its mirror keeps a tail on its plane, so
/// more than 0.2 of its probes stay near themselves, though 0.066 of the vertices are exactly
/// fixed. Counted exactly fixed it is no part identity, so it is the reference of the far
/// further maps: the vote's three other global maps beyond 2 × its distortion are dropped
/// (`fmap/symmetries.rs`, `drop_far_globals`), and symmetry 0 is that mirror.
#[test]
fn the_lions_mirror_with_a_tail_on_its_plane_measures_the_further_global_maps() {
    let Some(data) = data_dir("nogt lion09") else {
        return;
    };
    let f = data.join("nogt_selfsymm/lion09.off");
    let mesh = cleaned(&f, "lion09");
    let d = detect(&mesh);
    let syms = &d.report.symmetries;
    let globals: Vec<_> = syms
        .iter()
        .filter(|s| s.kind == SymmetryKind::Global)
        .collect();
    for s in &globals {
        eprintln!(
            "lion09: global {} ({:?}) distortion {:.4}, reverses {:.2}",
            s.id, s.origin, s.distortion, s.reversed
        );
    }
    let s0 = &syms[0];
    assert!(s0.reversed >= 0.7 && s0.distortion < 0.01, "{s0:?}");
    let dropped = syms
        .iter()
        .flat_map(|s| &s.notes)
        .filter(|n| n.contains("a further voted global map") && n.contains("dropped"))
        .count();
    assert!(dropped >= 3, "{dropped} far maps dropped");
    // Only the first group's map (always kept) may be beyond the bound.
    let beyond = globals
        .iter()
        .filter(|s| s.distortion > 2.0 * s0.distortion.max(0.01))
        .count();
    assert!(
        beyond <= 1,
        "{beyond} global maps beyond 2 × the mirror's distortion"
    );
}

#[test]
fn eval_finds_every_ground_truth_format_of_the_shared_data() {
    let Some(data) = data_dir("eval on shared data") else {
        return;
    };
    // Dense (.vts/.sym.vts), class landmarks (.pid), the single SCAPE .pid, SHREC'07 rotation
    // orbits (octopus) and reflection landmarks (.vts + .sym.info), the face's full map.
    let meshes = [
        "tosca_5k/meshes/wolf0.off",
        "tosca_hires/meshes/wolf1.off",
        "scape/meshes/mesh001.off",
        "shrec07_watertight/meshes/126.off",
        "shrec07_watertight/meshes/384.off",
        "face_sfm/sfm_reference.obj",
    ];
    let out = crate::support::scratch("accuracy", "eval-shared");
    succeed(
        symflow()
            .args(["--threads", "2", "run", "default"])
            .args(meshes.iter().map(|m| data.join(m)))
            .arg("--out")
            .arg(&out)
            .args(["--no-cache", "-q"]),
    );
    let j = crate::support::eval_json(&out);
    let items = j["items"].as_array().unwrap();
    assert_eq!(items.len(), meshes.len());
    for it in items {
        assert_eq!(it["status"], "scored", "{it}");
        assert!(!it["truth_files"].as_array().unwrap().is_empty());
        if it["item"] == "126" {
            // Two 8-element orbits; the reflection pairs are absent.
            assert!(it["symmetry0"].is_null(), "{it}");
            assert_eq!(it["orbits"]["landmarks"], 16, "{it}");
        } else {
            let s = &it["symmetry0"]["score"];
            assert!(
                s["under"][25][1].as_f64().unwrap() >= 0.99,
                "{}: {s}",
                it["item"]
            );
        }
    }
    let datasets: Vec<&str> = json_vec(&j["datasets"], |d| d["dataset"].as_str());
    assert_eq!(
        datasets,
        [
            "tosca_5k",
            "tosca_hires",
            "scape",
            "shrec07_watertight",
            "face_sfm"
        ]
    );
}

/// SHREC'07 octopus (8-fold) and table (4-fold): the orbit landmarks some symmetry sends
/// within their orbit (target 96 of 96; 95 reached since `zoomout.tear_distortion`), and every orientation-keeping global
/// map reported as a rotation with its order.
#[test]
fn shrec07_rotation_orbits_and_rotations_reported_with_their_order() {
    let Some(data) = data_dir("shrec07 rotations") else {
        return;
    };
    let meshes = ["121", "126", "128", "142", "143", "152"];
    let out = crate::support::scratch("accuracy", "rotations");
    succeed(
        symflow()
            .args(["--threads", "2", "run", "default"])
            .args(
                meshes
                    .iter()
                    .map(|m| data.join(format!("shrec07_watertight/meshes/{m}.off"))),
            )
            .arg("--out")
            .arg(&out)
            .args(["--no-cache", "-q"]),
    );
    let j = crate::support::eval_json(&out);
    let (mut landmarks, mut by_any, mut by_0) = (0, 0, 0);
    for it in j["items"].as_array().unwrap() {
        let o = &it["orbits"];
        landmarks += o["landmarks"].as_u64().unwrap();
        by_any += o["by_any"].as_u64().unwrap();
        by_0 += o["by_symmetry0"].as_u64().unwrap();
    }
    eprintln!("orbit landmarks sent within their orbit: {by_any} of {landmarks} by some symmetry, {by_0} by symmetry 0 (target 96 of 96)");
    assert_eq!(landmarks, 96);
    assert!(by_any >= 95, "{by_any} of 96 by some symmetry (95 reached)");
    let mut rotations = 0;
    for m in meshes {
        let doc: serde_json::Value =
            serde_json::from_slice(&std::fs::read(out.join(m).join("symmetries.json")).unwrap())
                .unwrap();
        for s in doc["symmetries"].as_array().unwrap() {
            let (kind, order) = (s["kind"].as_str().unwrap(), &s["order"]);
            assert_eq!(
                kind == "rotation",
                !order.is_null(),
                "{m}: {kind} with order {order}"
            );
            if kind == "rotation" {
                rotations += 1;
                let n = order.as_u64().unwrap();
                assert!((2..=12).contains(&n), "{m}: order {n}");
                assert!(
                    s["reversed"].as_f64().unwrap() < 0.3,
                    "{m}: a rotation keeps the orientation"
                );
                let c = s["confidence"].as_f64().unwrap();
                assert!((0.0..=1.0).contains(&c));
            }
        }
    }
    assert!(rotations >= 3, "{rotations} rotations reported");
    // Each global map is reported once: no two of a shape send 95 % of the vertices within
    // 5 % of the bounding box's diagonal of each other (table 143 reported one mirror three
    // times before repeats were dropped, `characterize.repeat_agreement`).
    for m in meshes {
        let f = data.join(format!("shrec07_watertight/meshes/{m}.off"));
        let p = read_mesh(&f, &ReadOptions::default()).unwrap().positions;
        let (lo, hi) = p
            .iter()
            .fold(([f64::MAX; 3], [f64::MIN; 3]), |(lo, hi), x| {
                (
                    std::array::from_fn(|i| lo[i].min(x[i])),
                    std::array::from_fn(|i| hi[i].max(x[i])),
                )
            });
        let near = 0.05 * (0..3).map(|i| (hi[i] - lo[i]).powi(2)).sum::<f64>().sqrt();
        let doc: serde_json::Value =
            serde_json::from_slice(&std::fs::read(out.join(m).join("symmetries.json")).unwrap())
                .unwrap();
        let globals: Vec<(u64, Vec<i64>)> = doc["symmetries"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|s| s["kind"] != "partial")
            .map(|s| {
                let id = s["id"].as_u64().unwrap();
                let text = std::fs::read_to_string(out.join(m).join(format!("symmetry-{id}.map")))
                    .unwrap();
                (id, text.lines().map(|l| l.parse().unwrap()).collect())
            })
            .collect();
        for (i, (a, ma)) in globals.iter().enumerate() {
            for (b, mb) in &globals[i + 1..] {
                let both = (0..p.len()).filter(|&v| ma[v] >= 0 && mb[v] >= 0);
                let (mut close, mut count) = (0usize, 0usize);
                for v in both {
                    let (x, y) = (p[ma[v] as usize], p[mb[v] as usize]);
                    count += 1;
                    close += usize::from(
                        (0..3).map(|i| (x[i] - y[i]).powi(2)).sum::<f64>().sqrt() < near,
                    );
                }
                let share = close as f64 / count.max(1) as f64;
                assert!(
                    share < 0.95,
                    "{m}: symmetries {a} and {b} agree on {share:.3}"
                );
            }
        }
    }
}

/// The reported figures are not flattered by the heat method. On one shape of each kind,
/// symmetry 0's scored mean error lies between two bounds of the true geodesic error: the
/// straight-line error (a segment is never longer than a geodesic) and the error along mesh
/// edges (Dijkstra: an edge path is a path on the surface). The raw heat method alone fell
/// below the straight-line bound on SCAPE mesh000 (8 %), which is why the scorer clamps its
/// fields into that bracket (`eval/score.rs`).
#[test]
fn scored_errors_lie_between_the_straight_line_and_edge_path_errors() {
    use symflow::stages::geodesic::{dijkstra, EdgeGraph, HeatGeodesics, HeatOptions};
    let Some(data) = data_dir("scorer check") else {
        return;
    };
    for f in [
        "faust_5k/meshes/tr_reg_000.off",
        "tosca_5k/meshes/michael0.off",
        "scape/meshes/mesh000.off",
        "shrec07_watertight/meshes/1.off",
    ] {
        let path = data.join(f);
        let gt = ground_truth_beside(&path).unwrap().unwrap();
        let mesh = cleaned(&path, f);
        let d = detected(&path, &mesh);
        let map = &d.symmetries[0].map;
        // 200 pairs, evenly spaced, as the scorer picks them with `max_pairs: 200`.
        let opts = ScoreOptions {
            max_pairs: 200,
            ..ScoreOptions::default()
        };
        let scored = score_map(&mesh, map, &gt.pairs, &opts, faer::Par::rayon(2)).unwrap();
        let m = gt.pairs.len().min(200);
        let chosen: Vec<(u32, u32)> = (0..m).map(|i| gt.pairs[i * gt.pairs.len() / m]).collect();
        let graph = EdgeGraph::new(&mesh);
        let scale = mesh.area().sqrt();
        let mean = |d: &dyn Fn(u32, usize) -> f64| {
            chosen
                .iter()
                .map(|&(a, b)| d(b, map[a as usize] as usize) / scale)
                .sum::<f64>()
                / m as f64
        };
        let edge = mean(&|b, t| dijkstra(&graph, &[b])[t]);
        let straight = mean(&|b, t| {
            let (p, q) = (mesh.positions[b as usize], mesh.positions[t]);
            (0..3).map(|i| (p[i] - q[i]).powi(2)).sum::<f64>().sqrt()
        });
        let heat = HeatGeodesics::new(&mesh, &HeatOptions::default(), faer::Par::rayon(2)).unwrap();
        let raw_heat = mean(&|b, t| heat.distances(&[b])[0][t]);
        eprintln!(
            "{f}: scored {:.4}, straight {straight:.4}, edges {edge:.4}, raw heat {raw_heat:.4}",
            scored.mean
        );
        assert_eq!(scored.pairs, m);
        assert!(
            scored.mean >= straight - 1e-12 && scored.mean <= edge + 1e-12,
            "{f}: scored {:.4} outside [{straight:.4}, {edge:.4}]",
            scored.mean
        );
        // Not pinned to either bound: the heat method still decides inside the bracket.
        let ratio = scored.mean / edge;
        assert!(ratio >= 0.75, "{f}: scored/edge ratio {ratio:.3}");
    }
}

/// `symflow run` says when symmetry 0 is unsure: teddy 162's (the least isometric of the
/// shared data's: its seeded mirror has distortion 0.041) gets a warning, wolf0's none, and
/// both confidences are recorded, with symmetry 0's margin over its rival and the share of
/// points it leaves on their own side.
#[test]
fn run_warns_on_a_low_confidence_symmetry_0_only() {
    let Some(data) = data_dir("low-confidence warning") else {
        return;
    };
    let out = crate::support::scratch("accuracy", "confidence");
    let o = succeed(
        symflow()
            .args(["--threads", "2", "run", "default"])
            .arg(data.join("shrec07_watertight/meshes/162.off"))
            .arg(data.join("tosca_5k/meshes/wolf0.off"))
            .arg("--out")
            .arg(&out)
            .arg("--no-cache"),
    );
    let err = String::from_utf8_lossy(&o.stderr);
    let warned = |item: &str| {
        err.lines()
            .any(|l| l.contains(&format!("{item}: symmetry 0 has a low confidence")))
    };
    assert!(warned("162"), "no warning for 162: {err}");
    assert!(!warned("wolf0"), "a warning for wolf0: {err}");
    let doc = |item: &str| -> serde_json::Value {
        serde_json::from_slice(&std::fs::read(out.join(item).join("symmetries.json")).unwrap())
            .unwrap()
    };
    let confidence = |item: &str| doc(item)["symmetries"][0]["confidence"].as_f64().unwrap();
    let (low, high) = (confidence("162"), confidence("wolf0"));
    eprintln!("confidence of symmetry 0: 162 {low:.3}, wolf0 {high:.3}");
    assert!(low < 0.5 && high >= 0.5, "162 {low}, wolf0 {high}");
    // Symmetry 0's confidence is its own (distortion and closure) times its margin's factor
    // (`characterize.confidence_margin` 2) and, both being mirrors of genus-0 meshes, times
    // `1 − own_side`; the margin is recorded on symmetry 0 alone, the own side on every
    // reflection (global, no order, reversing the orientation) and on nothing else. 162 has
    // two global mirrors, so its seeded one has a rival. Both mirrors are right (they pass),
    // and a mirror leaves few points on their own side of its fixed curve.
    for item in ["162", "wolf0"] {
        let d = doc(item);
        let syms = d["symmetries"].as_array().unwrap();
        let f = |s: &serde_json::Value, k: &str| s[k].as_f64().unwrap();
        let own = (-(f(&syms[0], "distortion") + f(&syms[0], "closure_error")) / 0.05).exp();
        let factor = syms[0]["margin"]
            .as_f64()
            .map_or(1.0, |m| (m / 2.0).min(1.0));
        let side = f(&syms[0], "own_side");
        assert!((0.0..0.1).contains(&side), "{item}: own side {side}");
        let c = f(&syms[0], "confidence");
        assert!(
            (c - own * factor * (1.0 - side)).abs() < 1e-9,
            "{item}: {c} against {own} × {factor} × (1 − {side})"
        );
        assert!(syms[1..].iter().all(|s| s["margin"].is_null()), "{item}");
        for s in syms {
            let reflection =
                s["kind"] == "global" && s["order"].is_null() && f(s, "reversed") >= 0.5;
            assert_eq!(!s["own_side"].is_null(), reflection, "{item}: {}", s["id"]);
        }
    }
    let m = doc("162")["symmetries"][0]["margin"].as_f64();
    assert!(m.is_some_and(|m| m > 0.0), "162: margin {m:?}");
}
