//! Partial symmetries among the legs of the TOSCA four-legged animals (issue: "at least three
//! partial symmetries among the legs besides the global one, each with distortion under
//! 0.05"; the paper's Fig. 4 shows three of the six leg combinations of a horse).
//!
//! Legs come from the shared landmarks (`tosca_hires/corrs/<class>.pid`, 0-based): landmark 5,
//! 7, 9, 11 are the tips of the front-left, back-left, back-right and front-right legs and 4, 6,
//! 8, 10 the outer junctions of the same legs with the body. A vertex is *on leg `a`* when its
//! distance along the edges to tip `a` is below the tip's distance to junction `a`. A partial
//! symmetry *relates legs `a` and `b`* when its map sends tip `a` onto leg `b` and tip `b` onto
//! leg `a` (the map is an involution between the two legs).

use std::path::Path;

use symflow::stages::fmap::SymmetryKind;
use symflow::stages::geodesic::{dijkstra, EdgeGraph};
use symflow::stages::mesh::{clean, read_mesh, CleanOptions, ReadOptions};

use crate::detection::detected;
use crate::support::data_dir;

const LEGS: [&str; 4] = ["front-left", "back-left", "back-right", "front-right"];

/// `(tips, junctions)` of the four legs, vertex ids.
fn legs(data: &Path, class: &str) -> ([u32; 4], [u32; 4]) {
    let text = std::fs::read_to_string(data.join(format!("tosca_hires/corrs/{class}.pid")))
        .expect("landmark file");
    let v: Vec<u32> = text
        .lines()
        .filter_map(|l| l.split_whitespace().next()?.parse().ok())
        .collect();
    ([v[5], v[7], v[9], v[11]], [v[4], v[6], v[8], v[10]])
}

/// For every partial symmetry with distortion under 0.05, the leg pairs `(a, b)`, `a < b`,
/// it relates.
fn leg_symmetries(data: &Path, name: &str) -> Vec<(usize, Vec<(usize, usize)>)> {
    let class: String = name.chars().take_while(|c| c.is_alphabetic()).collect();
    let path = data.join(format!("tosca_hires/meshes/{name}.off"));
    let raw = read_mesh(&path, &ReadOptions::default()).unwrap();
    let (mesh, report) = clean(&raw, name, &CleanOptions::default()).unwrap();
    assert_eq!(
        report.kept_vertices.len(),
        raw.n_verts(),
        "{name}: renumbered"
    );
    let (tips, junctions) = legs(data, &class);
    let graph = EdgeGraph::new(&mesh);
    let from_tip: Vec<Vec<f64>> = tips.iter().map(|&t| dijkstra(&graph, &[t])).collect();
    let radius: Vec<f64> = (0..4).map(|a| from_tip[a][junctions[a] as usize]).collect();
    let on_leg = |v: i32, b: usize| v >= 0 && from_tip[b][v as usize] < radius[b];
    let d = detected(&path, &mesh);
    d.symmetries
        .iter()
        .filter(|s| s.kind == SymmetryKind::Partial && s.distortion < 0.05)
        .map(|s| {
            let related: Vec<(usize, usize)> = (0..4)
                .flat_map(|a| (a + 1..4).map(move |b| (a, b)))
                .filter(|&(a, b)| {
                    on_leg(s.map[tips[a] as usize], b) && on_leg(s.map[tips[b] as usize], a)
                })
                .collect();
            (s.id, related)
        })
        .filter(|(_, r)| !r.is_empty())
        .collect()
}

#[test]
fn four_legged_animals_have_three_partial_symmetries_among_the_legs() {
    let Some(data) = data_dir("partial symmetries of the four-legged animals") else {
        return;
    };
    // Every pose of the three TOSCA four-legged animals.
    for name in [
        "cat0", "cat1", "cat4", "dog0", "dog5", "wolf0", "wolf1", "wolf2",
    ] {
        let found = leg_symmetries(&data, name);
        let described: Vec<String> = found
            .iter()
            .map(|(id, r)| {
                let legs: Vec<String> = r
                    .iter()
                    .map(|&(a, b)| format!("{} ↔ {}", LEGS[a], LEGS[b]))
                    .collect();
                format!("#{id}: {}", legs.join(", "))
            })
            .collect();
        eprintln!("{name}: {}", described.join("; "));
        assert!(
            found.len() >= 3,
            "{name}: {} partial symmetries relate two legs: {described:?}",
            found.len()
        );
        // Overlapping: together they relate at least three different pairs of legs.
        let mut pairs: Vec<(usize, usize)> = found.iter().flat_map(|(_, r)| r.clone()).collect();
        pairs.sort_unstable();
        pairs.dedup();
        assert!(pairs.len() >= 3, "{name}: leg pairs related {pairs:?}");
    }
}
