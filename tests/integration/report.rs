//! `symflow report` and `run --report` on generated shapes: every page and image written,
//! nothing referenced outside the report, bad items marked while the rest is written, a
//! folder that is no run a clear error; the coloured PLY export read back by symflow's own
//! reader; and, in headless Chromium, the pages load with every image, no script error, no
//! request off the machine, and a WebGL view that drew something.

use std::path::{Path, PathBuf};
use std::process::Command;

use symflow::report::colour::symmetry_colours;
use symflow::stages::mesh::parse_ply_coloured;

use crate::support::{files_below, scratch, succeed, symflow, Scratch};

/// `symflow run default ITEMS --out DIR/run --report`, once per test: `(DIR, DIR/run)`.
fn run_with_report(name: &str, items: &[&str]) -> (Scratch, PathBuf) {
    let d = scratch("report", name);
    let run = d.join("run");
    succeed(
        symflow()
            .args(["--threads", "2", "run", "default"])
            .args(items)
            .arg("--out")
            .arg(&run)
            .args(["--no-cache", "-q", "--report"]),
    );
    (d, run)
}

/// Every `src="…"` and `href="…"` of an HTML text.
fn references(html: &str) -> Vec<String> {
    ["src=\"", "href=\""]
        .iter()
        .flat_map(|attr| {
            html.split(attr)
                .skip(1)
                .map(|r| r.split('"').next().unwrap().to_string())
        })
        .collect()
}

#[test]
fn a_run_report_references_only_its_own_files_and_draws_every_symmetry() {
    let (_d, run) = run_with_report("creature", &["builtin:creature"]);
    let rep = run.join("report");
    let pages: Vec<PathBuf> = files_below(&rep)
        .into_iter()
        .filter(|p| p.extension().is_some_and(|e| e == "html"))
        .collect();
    assert_eq!(pages.len(), 2, "index and one item page: {pages:?}");
    let mut images = 0;
    for page in &pages {
        let html = std::fs::read_to_string(page).unwrap();
        for r in references(&html) {
            assert!(
                !r.contains("://") && !r.starts_with("//"),
                "{}: remote {r}",
                page.display()
            );
            let target = page.parent().unwrap().join(&r);
            assert!(target.is_file(), "{}: {r} is missing", page.display());
            images += usize::from(r.ends_with(".png"));
        }
    }
    // Two renders and a heatmap per symmetry, and the thumbnail.
    let doc: serde_json::Value =
        serde_json::from_slice(&std::fs::read(run.join("creature/symmetries.json")).unwrap())
            .unwrap();
    let n = doc["symmetries"].as_array().unwrap().len();
    assert!(n >= 2, "{n} symmetries");
    assert_eq!(images, 3 * n + 1, "images referenced");
    let viewer = std::fs::read_to_string(rep.join("viewer.js")).unwrap();
    assert!(
        !viewer.contains("http") && !viewer.contains("fetch("),
        "the viewer stays local"
    );
}

#[test]
fn a_bad_item_is_marked_with_its_reason_and_a_non_run_is_a_usage_error() {
    let (_d, run) = run_with_report("bad", &["builtin:creature", "builtin:icosphere:3"]);
    std::fs::write(run.join("icosphere-3/symmetries.json"), "{ not json").unwrap();
    std::fs::remove_file(run.join("creature/symmetry-1.map")).unwrap();
    let out = run.join("again");
    let o = succeed(symflow().arg("report").arg(&run).arg("-o").arg(&out));
    let err = String::from_utf8_lossy(&o.stderr);
    let index = std::fs::read_to_string(out.join("index.html")).unwrap();
    assert!(
        index.contains("not JSON"),
        "the corrupt item's reason: {err}"
    );
    assert!(
        index.contains("symmetry-1.map"),
        "the missing map is named: {err}"
    );
    for item in ["creature", "icosphere-3"] {
        let page = std::fs::read_to_string(out.join(format!("items/{item}.html"))).unwrap();
        assert!(page.contains("Not drawn: "), "{item}");
    }
    assert!(err.contains("2 not drawn"), "{err}");
    // A folder without run.json: exit 2, nothing written.
    let empty = scratch("report", "empty");
    let o = symflow()
        .arg("report")
        .arg(&empty)
        .arg("-o")
        .arg(empty.join("r"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("is not a run folder"), "{err}");
    assert!(!empty.join("r").exists());
}

#[test]
fn the_coloured_ply_reads_back_with_the_same_vertices_faces_and_colours() {
    let (_d, run) = run_with_report("ply", &["builtin:creature"]);
    let ply = run.join("c.ply");
    succeed(
        symflow()
            .arg("export")
            .arg(&run)
            .args(["--item", "creature", "--what", "colored", "--symmetry", "0"])
            .args(["--format", "ply", "-o"])
            .arg(&ply),
    );
    let (mesh, colours) = parse_ply_coloured("c.ply", &std::fs::read(&ply).unwrap()).unwrap();
    let c = symflow::stages::shapes::creature(0.03);
    assert_eq!(mesh.faces, c.mesh.faces);
    let moved = mesh
        .positions
        .iter()
        .zip(&c.mesh.positions)
        .map(|(a, b)| (0..3).map(|i| (a[i] - b[i]).abs()).fold(0.0, f64::max))
        .fold(0.0, f64::max);
    assert!(moved < 1e-6, "positions moved by {moved} (f32 precision)");
    // The colours are the report's colouring of symmetry 0's map.
    let map: Vec<Option<u32>> = std::fs::read_to_string(run.join("creature/symmetry-0.map"))
        .unwrap()
        .lines()
        .map(|l| u32::try_from(l.parse::<i64>().unwrap()).ok())
        .collect();
    assert_eq!(
        colours.unwrap(),
        symmetry_colours(&c.mesh.positions, &map, 0.01)
    );
}

/// Headless Chromium, or `None` (with a visible message; a failure under
/// `SYMFLOW_REQUIRE_BROWSER=1`, as CI sets).
fn chromium() -> Option<PathBuf> {
    let found = ["chromium", "chromium-browser", "google-chrome"]
        .iter()
        .map(|b| PathBuf::from("/usr/bin").join(b))
        .find(|p| p.exists());
    if found.is_none() {
        assert!(
            std::env::var("SYMFLOW_REQUIRE_BROWSER").as_deref() != Ok("1"),
            "no Chromium in /usr/bin and SYMFLOW_REQUIRE_BROWSER=1"
        );
        eprintln!("SKIPPED the browser test: no Chromium (apt-get install chromium)");
    }
    found
}

/// Chromium headless on `page` with `extra` flags: (stdout, stderr). Every host name maps to
/// nothing, so any request off the machine fails (and shows in the log).
fn browse(bin: &Path, profile: &Path, page: &Path, extra: &[String]) -> (String, String) {
    let o = Command::new(bin)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--use-angle=swiftshader",
            "--enable-unsafe-swiftshader",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--no-first-run",
            "--host-resolver-rules=MAP * ~NOTFOUND",
            "--enable-logging=stderr",
            "--v=0",
            "--virtual-time-budget=5000",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(extra)
        .arg(format!("file://{}", page.display()))
        .output()
        .unwrap();
    (
        String::from_utf8_lossy(&o.stdout).into(),
        String::from_utf8_lossy(&o.stderr).into(),
    )
}

#[test]
fn the_pages_load_in_headless_chromium_with_every_image_and_a_drawn_view() {
    let Some(bin) = chromium() else {
        return;
    };
    let (_d, run) = run_with_report("browser", &["builtin:creature"]);
    let rep = run.join("report");
    let profile = run.join("chromium-profile");
    for page in [rep.join("index.html"), rep.join("items/creature.html")] {
        let (dom, log) = browse(&bin, &profile, &page, &["--dump-dom".into()]);
        // What the page's scripts logged; SwiftShader's own performance notes are no errors.
        let console: Vec<&str> = log
            .lines()
            .filter(|l| l.contains("CONSOLE") && !l.contains("GL Driver Message"))
            .collect();
        assert!(
            console.is_empty(),
            "{}: script messages: {console:?}",
            page.display()
        );
        let count = dom
            .split("data-images=\"")
            .nth(1)
            .and_then(|r| r.split('"').next());
        let (loaded, total) = count
            .and_then(|c| c.split_once('/'))
            .unwrap_or_else(|| panic!("{}: no image count in the DOM", page.display()));
        assert!(
            total != "0" && loaded == total,
            "{}: {loaded} of {total} images",
            page.display()
        );
        if page.ends_with("creature.html") {
            assert!(
                dom.contains("data-viewer=\"drawn\""),
                "the WebGL view did not draw"
            );
        }
    }
    // A picked vertex shows its image under the chosen symmetry: the creature's mirror sends
    // vertex 0 to the vertex symmetry-0.map names.
    let image: i64 = std::fs::read_to_string(run.join("creature/symmetry-0.map"))
        .unwrap()
        .lines()
        .next()
        .unwrap()
        .parse()
        .unwrap();
    let link = PathBuf::from(format!(
        "{}#pick=0&sym=0",
        rep.join("items/creature.html").display()
    ));
    let (dom, _) = browse(&bin, &profile, &link, &["--dump-dom".into()]);
    assert!(
        dom.contains(&format!("vertex 0 → vertex {image}")),
        "the pick of vertex 0 does not show its image {image}"
    );
    // The WebGL canvas drew something: its part of a screenshot is not one flat colour.
    let shot = run.join("item.png");
    browse(
        &bin,
        &profile,
        &rep.join("items/creature.html"),
        &[
            format!("--screenshot={}", shot.display()),
            "--window-size=900,900".into(),
        ],
    );
    let img = image::open(&shot).unwrap().to_rgb8();
    // The canvas sits below the heading, 640 × 480 from the page's left margin.
    let mut colours: Vec<[u8; 3]> = (300..700)
        .step_by(7)
        .flat_map(|y| (40..600).step_by(7).map(move |x| (x, y)))
        .map(|(x, y)| img.get_pixel(x, y).0)
        .collect();
    colours.sort_unstable();
    colours.dedup();
    assert!(
        colours.len() > 20,
        "the view is flat: {} colours",
        colours.len()
    );
}

#[test]
fn the_index_shows_what_symflow_eval_kept_beside_the_run() {
    let Some(data) = crate::support::data_dir("report with eval") else {
        return;
    };
    let mesh = data.join("tosca_5k/meshes/cat0.off");
    let (_d, run) = run_with_report("eval", &[mesh.to_str().unwrap()]);
    let printed = crate::support::eval_json(&run);
    let kept: serde_json::Value =
        serde_json::from_slice(&std::fs::read(run.join("eval.json")).unwrap()).unwrap();
    assert_eq!(printed, kept, "eval.json is what --format json prints");
    let mean = kept["items"][0]["symmetry0"]["score"]["mean"]
        .as_f64()
        .unwrap();
    succeed(symflow().arg("report").arg(&run).arg("-q"));
    let index = std::fs::read_to_string(run.join("report/index.html")).unwrap();
    assert!(index.contains("<h2>Evaluation</h2>"), "no evaluation table");
    assert!(
        index.contains(&format!("<td>{mean:.4}</td>")),
        "symmetry 0's mean error {mean:.4}"
    );
    assert!(index.contains(">tosca_5k<"), "the dataset row");
    assert_eq!(
        index.matches("<polyline").count(),
        1,
        "one curve for the one scored dataset"
    );
}
