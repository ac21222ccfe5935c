//! Developer harness: runs the detection chain on mesh files and scores symmetry 0 against the
//! shared ground truth. `cargo run --release --example detect -- ../shared/data MESH...`

use std::path::PathBuf;
use std::time::Instant;

use faer::Par;
use symflow::eval::{ground_truth_for, score_map, ScoreOptions};
use symflow::stages::bdm::{biharmonic_embedding, BdmOptions};
use symflow::stages::characterize::{characterize, CharacterizeOptions};
use symflow::stages::descriptors::{wks, WksOptions};
use symflow::stages::eigs::{eigs, EigsOptions};
use symflow::stages::fmap::{symmetry_maps, FmapOptions};
use symflow::stages::laplacian::{cotan_laplacian, LaplacianOptions};
use symflow::stages::mesh::{clean, read_mesh, CleanOptions, ReadOptions};
use symflow::stages::sample::{farthest_point_sampling, SampleOptions};
use symflow::stages::vote::{vote, VoteOptions};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let data = PathBuf::from(&args[0]);
    let par = Par::rayon(2);
    let n_sample: usize = std::env::var("NS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(100);
    for m in &args[1..] {
        let path = PathBuf::from(m);
        let t = Instant::now();
        let raw = if m.starts_with("builtin:") {
            symflow::stages::shapes::builtin(m).unwrap().mesh
        } else {
            read_mesh(&path, &ReadOptions::default()).unwrap()
        };
        let (mesh, _rep) = clean(&raw, m, &CleanOptions::default()).unwrap();
        let ops = cotan_laplacian(&mesh, &LaplacianOptions::default()).unwrap();
        let spec = eigs(
            &ops,
            &EigsOptions {
                k: 100,
                ..Default::default()
            },
            par,
        )
        .unwrap();
        let t_eigs = t.elapsed().as_secs_f64();
        let t = Instant::now();
        let emb = biharmonic_embedding(&spec, &BdmOptions::default()).unwrap();
        let desc = wks(&spec, &WksOptions::default()).unwrap();
        let t_desc = t.elapsed().as_secs_f64();
        let t = Instant::now();
        let s = farthest_point_sampling(
            &mesh,
            &emb,
            &SampleOptions {
                n_sample,
                ..Default::default()
            },
            par,
        )
        .unwrap();
        let t_s = t.elapsed().as_secs_f64();
        let t = Instant::now();
        let mut vo = VoteOptions::default();
        if let Some(x) = std::env::var("LR").ok().and_then(|s| s.parse::<f64>().ok()) {
            vo.link_radius = x;
        }
        if let Some(x) = std::env::var("MAXS")
            .ok()
            .and_then(|s| s.parse::<usize>().ok())
        {
            vo.max_symmetries = x;
        }
        let v = vote(&emb, &desc, &s.vertices, &vo).unwrap();
        let t_v = t.elapsed().as_secs_f64();
        let t = Instant::now();
        let mut fo = FmapOptions::default();
        let env = |k: &str| std::env::var(k).ok().and_then(|s| s.parse::<f64>().ok());
        if let Some(x) = env("KI") {
            fo.zoomout.k_init = x as usize;
        }
        if let Some(x) = env("KF") {
            fo.zoomout.k_final = x as usize;
        }
        if let Some(x) = env("MU") {
            fo.zoomout.mu = x;
        }
        if let Some(x) = env("STEP") {
            fo.zoomout.step = x as usize;
        }
        if let Some(x) = env("FI") {
            fo.zoomout.final_iterations = x as usize;
        }
        let mut v = v;
        if env("GONLY").is_some() {
            v.groups.truncate(1);
        }
        let syms = symmetry_maps(&mesh, &spec, &emb, &v, &fo);
        let t_f = t.elapsed().as_secs_f64();
        let t = Instant::now();
        let rep = characterize(&mesh, &emb, &syms, &CharacterizeOptions::default());
        let t_c = t.elapsed().as_secs_f64();
        let name = path.file_name().unwrap().to_string_lossy();
        print!(
            "{name}\tn={}\teigs {t_eigs:.2}s desc {t_desc:.2} sample {t_s:.2} vote {t_v:.2} fmap {t_f:.2} char {t_c:.2}\tcands {} groups {:?}",
            mesh.n_verts(),
            v.candidates.len(),
            v.groups.iter().map(|g| (g.global, g.pairs.len())).collect::<Vec<_>>()
        );
        if let Some(s0) = rep.symmetries.first() {
            if m.starts_with("builtin:creature") {
                let c = symflow::stages::shapes::creature(0.03);
                let ok = (0..c.mirror.len())
                    .filter(|&v| s0.map[v] == c.mirror[v] as i32)
                    .count();
                print!("\texact mirror {:.4}", ok as f64 / c.mirror.len() as f64);
                for s in &rep.symmetries {
                    let legs = s.pairs.iter().filter(|p| matches!((c.leg[p[0] as usize], c.leg[p[1] as usize]), (Some(a), Some(b)) if a != b)).count();
                    print!(
                        "\n   {:?} {} pairs, {} leg-leg, dist {:.3} cov {:.2}",
                        s.kind,
                        s.pairs.len(),
                        legs,
                        s.distortion,
                        s.coverage
                    );
                }
            }
            if let Ok(Some(gt)) = ground_truth_for(&data, &path) {
                let sc =
                    score_map(&mesh, &s0.map, &gt.pairs, &ScoreOptions::default(), par).unwrap();
                print!(
                    "\tmean {:.4} med {:.4} <0.25 {:.3}",
                    sc.mean,
                    sc.median,
                    sc.fraction_under(0.25)
                );
            }
            let parts: Vec<String> = rep
                .symmetries
                .iter()
                .map(|s| {
                    format!(
                        "{:?}/{}p cov {:.2} dist {:.3} off {:.3}",
                        s.kind,
                        s.pairs.len(),
                        s.coverage,
                        s.distortion,
                        s.offdiag_score
                    )
                })
                .collect();
            print!("\n   {}", parts.join(" | "));
        }
        println!();
    }
}
