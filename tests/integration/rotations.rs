//! Rotation groups on shapes with known turns: the built-in star of N alike arms.

use std::path::Path;

use symflow::stages::shapes::{star, Star, STAR_SPACING};

use crate::support::{scratch, succeed, symflow, Scratch};

/// A reported symmetry: kind, order, origin and vertex map.
type Symmetry = (String, Option<u64>, String, Vec<i64>);

/// Every symmetry of `item` in `symmetries.json`, with its map.
fn symmetries(out: &Path, item: &str) -> Vec<Symmetry> {
    let doc: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join(item).join("symmetries.json")).unwrap())
            .unwrap();
    doc["symmetries"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| {
            let file = out.join(item).join(s["map_file"].as_str().unwrap());
            let map = std::fs::read_to_string(&file)
                .unwrap()
                .lines()
                .map(|l| l.parse().unwrap())
                .collect();
            (
                s["kind"].as_str().unwrap().to_string(),
                s["order"].as_u64(),
                s["origin"].as_str().unwrap().to_string(),
                map,
            )
        })
        .collect()
}

/// `symflow run default builtin:star:8` with `extra` arguments into a scratch folder
/// `name`: the folder, the star (its positions are the run's mesh) and its symmetries.
fn run_star8(name: &str, extra: &[&str]) -> (Scratch, Star, Vec<Symmetry>) {
    let d = scratch("rotations", name);
    succeed(
        symflow()
            .args([
                "--threads",
                "2",
                "run",
                "default",
                "builtin:star:8",
                "--out",
            ])
            .arg(&*d)
            .args(["--no-cache", "-q"])
            .args(extra),
    );
    let syms = symmetries(&d, "star-8");
    (d, star(8, STAR_SPACING), syms)
}

fn gcd(a: u64, b: u64) -> u64 {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}

/// An eight-armed star has seven turns about its axis (orders 8, 4, 8, 2, 8, 4, 8). The vote
/// finds flips about arms at best; the arm cycle's turn (`fmap/arms.rs`) and its powers
/// complete the seven. Each turn by `j` arms must be reported as a rotation of order
/// `8 / gcd(8, j)` whose map sends nine in ten probe vertices within one arm radius of
/// where the turn puts them.
#[test]
fn an_eight_armed_star_reports_its_seven_turns_each_where_the_known_turn_puts_the_vertices() {
    let arms = 8u64;
    let (_d, st, syms) = run_star8("star", &[]);
    let p = &st.mesh.positions;
    assert!(
        syms.iter().all(|s| s.3.len() == p.len()),
        "the run's mesh is the star's"
    );
    assert!(
        syms.iter().any(|s| s.2 == "arms"),
        "no map seeded by the arm cycle"
    );
    let probes: Vec<usize> = (0..p.len()).step_by(p.len() / 400).collect();
    for j in 1..arms {
        let a = std::f64::consts::TAU * j as f64 / arms as f64;
        let (sin, cos) = a.sin_cos();
        // The share of probes a map sends within 0.1 (the arm radius) of their turned place,
        // turning either way (the sense of the arm cycle is not fixed).
        let near = |map: &[i64], sense: f64| {
            probes
                .iter()
                .filter(|&&v| {
                    let x = p[v];
                    let r = [
                        cos * x[0] - sense * sin * x[2],
                        x[1],
                        sense * sin * x[0] + cos * x[2],
                    ];
                    let y = p[map[v] as usize];
                    let e = (y[0] - r[0]).powi(2) + (y[1] - r[1]).powi(2) + (y[2] - r[2]).powi(2);
                    e.sqrt() < 0.1
                })
                .count() as f64
                / probes.len() as f64
        };
        let want = arms / gcd(arms, j);
        let found = syms.iter().any(|(kind, order, _, map)| {
            kind == "rotation" && *order == Some(want) && near(map, 1.0).max(near(map, -1.0)) >= 0.9
        });
        assert!(
            found,
            "no rotation of order {want} turns the star by {j} arms"
        );
    }
}

/// With the extrinsic seeds on, the flat star's three principal planes are all mirrors of it:
/// the plane of the arms (top ↔ bottom) and two planes across it. Each seeded map is as
/// isometric as a group member (its distortion is within `MAX_SEED_DISTORTION` × the best
/// map's, floored at `DISTORTION_FLOOR` as the group's bound is: the flips the vote finds are
/// near-exact on this grid, 0.0006), so all three are kept, the top ↔ bottom mirror among
/// them, which sends every vertex to its image below the plane. Symmetry 0 is a mirror: the
/// vote's own since the orientation term (a voted map before a seeded one), else the seeded
/// top ↔ bottom one.
#[test]
fn the_flat_stars_principal_planes_seed_three_mirrors_and_symmetry_0_is_a_mirror() {
    let (_d, st, syms) = run_star8("star-planes", &["--set", "fmap.extrinsic_seeds=3"]);
    let p = &st.mesh.positions;
    let seeded = syms.iter().filter(|s| s.2 == "extrinsic").count();
    assert_eq!(seeded, 3, "mirrors seeded by the principal planes");
    let (kind, order, origin, _) = &syms[0];
    assert_eq!(
        (kind.as_str(), *order),
        ("global", None),
        "symmetry 0 from {origin}"
    );
    let below = |map: &[i64]| {
        (0..p.len())
            .filter(|&v| {
                let (x, y) = (p[v], p[map[v] as usize]);
                (x[0] - y[0]).abs() + (x[1] + y[1]).abs() + (x[2] - y[2]).abs() < 0.05
            })
            .count()
    };
    let best = syms
        .iter()
        .filter(|s| s.2 == "extrinsic")
        .map(|s| below(&s.3))
        .max()
        .unwrap_or(0);
    assert!(
        best * 10 >= p.len() * 9,
        "the best seeded mirror sends {best} of {} vertices to their image in y",
        p.len()
    );
}
