//! The two halves of a global symmetry's dense map (`zoomout.rs` has the method): the start
//! chosen on the samples among the `k_init` runs ([`select_start`]), then its dense
//! refinement, with the other starts tried when the map tears ([`refine_start`]). Split so
//! that the `fmap` stage can compare the global groups' starts before refining any
//! (`FmapOptions::pre_drop`).

use rayon::prelude::*;

use super::dense::{refine, Refine};
use super::flip::Origin;
use super::orient::{Orient, OrientationOps};
use super::orientation::{reversed_fraction, sample_triangles, vertex_normals};
use super::partial::probes;
use super::tear::{torn_fraction, TEAR_LENGTH};
use super::zoomout::{
    euclidean_fps, fit_pairs, start_orientation, zoomout_on_samples, Candidate, DenseMap,
    PairSense, ZoomOutOptions, KEEPS, REVERSES, TEAR_GAIN,
};
use crate::bdm::Embedding;
use crate::eigs::Spectrum;
use crate::geodesic::EdgeGraph;
use crate::mesh::Mesh;

/// The dense map of the symmetry that swaps each `pairs[i][0] ↔ pairs[i][1]`.
/// `mass` `(n_verts,)` weighs the final fit. With `opts.orient > 0` the orientation operators are
/// built here, as the `fmap` stage builds them once per mesh.
pub fn global_map(
    mesh: &Mesh,
    spec: &Spectrum,
    emb: &Embedding,
    mass: &[f64],
    pairs: &[[u32; 2]],
    opts: &ZoomOutOptions,
) -> DenseMap {
    let kf = opts.k_final.max(opts.select_at);
    let ops = (opts.orient > 0.0).then(|| super::orient::orientation_ops(mesh, spec, kf));
    dense_map(&Seed {
        mesh,
        spec,
        emb,
        mass,
        pairs,
        sense: PairSense::Swap,
        orient: ops.as_ref(),
        opts,
        genus: crate::mesh::genus(mesh),
        graph: &EdgeGraph::new(mesh),
    })
}

/// The dense map of `seed`, its pairs read as `seed.sense` says. A [`PairSense::Directed`]
/// seed is a rotation's: no reflection is preferred to it (`prefer_reflection`) and its fits
/// are projected on the orthogonal matrices, never the involutions. `seed.orient` holds the
/// orientation operators at `k_final` or more (`orient.rs`), used when `opts.orient > 0`.
pub fn dense_map(seed: &Seed<'_>) -> DenseMap {
    refine_start(seed, select_start(seed))
}

/// What a dense map is made from: the shape, the seed pairs and the options.
#[derive(Clone, Copy)]
pub struct Seed<'a> {
    /// The mesh.
    pub mesh: &'a Mesh,
    /// Its spectrum.
    pub spec: &'a Spectrum,
    /// Its biharmonic embedding.
    pub emb: &'a Embedding,
    /// Lumped vertex areas summing to 1, `(n_verts,)`.
    pub mass: &'a [f64],
    /// The seed pairs.
    pub pairs: &'a [[u32; 2]],
    /// How the pairs read.
    pub sense: PairSense,
    /// Orientation operators at `k_final` or more, when the term is on.
    pub orient: Option<&'a OrientationOps>,
    /// ZoomOut's options.
    pub opts: &'a ZoomOutOptions,
    /// The mesh's genus (`mesh::genus`, computed once per mesh; `None` when the mesh is not
    /// one connected manifold part), for the flipped-limb rule (`flip.rs`).
    pub genus: Option<i64>,
    /// The mesh's edge graph (built once per mesh), for the dense refinement's descents.
    pub graph: &'a EdgeGraph,
}

/// The vertex normals and the samples' triangles of the orientation tests (`orientation.rs`).
type Triangles = (Vec<[f64; 3]>, Vec<Option<[u32; 2]>>);

/// The start chosen on the samples ([`select_start`]), before the dense refinement
/// ([`refine_start`]).
pub struct Start {
    samples: Vec<u32>,
    starts: Vec<usize>,
    /// How the notes name each run (`k_init 12`, or with `under the mirror's relation`).
    names: Vec<String>,
    runs: Vec<Candidate>,
    best: usize,
    reversed: Option<Vec<f64>>,
    triangles: Option<Triangles>,
    k_sel: usize,
    notes: Vec<String>,
}

impl Start {
    /// The isometric distortion of the chosen start's map of the samples (biharmonic, over
    /// the diameter, on 200 probe samples: the measure of `whole_distortion`).
    pub fn distortion(&self) -> f64 {
        self.runs[self.best].distortion
    }

    /// Fraction of the chosen start's probe samples sent within `radius` × diameter of
    /// themselves (a part identity fixes much of the shape).
    pub fn fixed_fraction(&self, emb: &Embedding, radius: f64) -> f64 {
        let t = &self.runs[self.best].t_s;
        let probe: Vec<usize> = probes(&(0..self.samples.len() as u32).collect::<Vec<_>>(), 200)
            .into_iter()
            .map(|i| i as usize)
            .collect();
        let fixed = probe
            .iter()
            .filter(|&&i| {
                let (v, w) = (self.samples[i], self.samples[t[i] as usize]);
                emb.dist(v as usize, w as usize) < radius * emb.diameter
            })
            .count();
        fixed as f64 / probe.len().max(1) as f64
    }
}

/// Runs ZoomOut on the samples from every `k_init` and chooses the start to refine (the
/// first half of [`dense_map`]).
pub fn select_start(seed: &Seed<'_>) -> Start {
    let Seed {
        mesh,
        spec,
        emb,
        pairs,
        sense,
        orient,
        opts,
        ..
    } = *seed;
    let directed = sense == PairSense::Directed;
    let n = spec.n_verts;
    let kf = opts.k_final.clamp(1, spec.k);
    let step = opts.step.max(1);
    let mut notes = Vec::new();
    // The iterations' samples, with the voted pairs' vertices so the selection below can
    // check them.
    let mut samples: Vec<u32> = if n <= opts.samples {
        (0..n as u32).collect()
    } else {
        euclidean_fps(mesh, opts.samples)
    };
    samples.extend(pairs.iter().flatten());
    samples.sort_unstable();
    samples.dedup();
    let mut starts: Vec<usize> = opts.k_init.iter().map(|&k| k.clamp(1, kf)).collect();
    starts.sort_unstable();
    starts.dedup();
    if starts.is_empty() {
        starts.push(kf.min(8));
    }
    let k_sel = opts.select_at.clamp(1, kf);
    let ops = orient.filter(|o| opts.orient > 0.0 && kf <= o.k);
    let t0 = std::time::Instant::now();
    // Each start's orientation relation, from the plain fit of its pairs. A swap whose fit is
    // closer to a turn's relation (a half turn: left ↔ right and front ↔ back) may still be a
    // mirror's pairs, and the term would hold it to the turn; so that start is also run under
    // the mirror's relation, appended after the starts, for `prefer_reflection` below.
    let mut plan: Vec<(usize, Option<Orient>)> = starts
        .par_iter()
        .map(|&k0| {
            (
                k0,
                ops.map(|t| start_orientation(spec, pairs, sense, k0, opts.mu, t)),
            )
        })
        .collect();
    let n_main = plan.len();
    if !directed && opts.prefer_reflection > 0.0 {
        let turned: Vec<usize> = plan
            .iter()
            .filter(|(_, o)| *o == Some(Orient::Keeps))
            .map(|&(k0, _)| k0)
            .collect();
        plan.extend(turned.into_iter().map(|k0| (k0, Some(Orient::Reverses))));
    }
    starts.extend(plan[n_main..].iter().map(|&(k0, _)| k0));
    // How the notes name each run.
    let names: Vec<String> = starts
        .iter()
        .enumerate()
        .map(|(i, k)| match i < n_main {
            true => format!("k_init {k}"),
            false => format!("k_init {k} under the mirror's relation"),
        })
        .collect();
    // The starts are independent runs: in parallel (each result depends on its start only).
    let runs: Vec<Candidate> = plan
        .par_iter()
        .map(|&(k0, o)| {
            let term = ops.zip(o).map(|(t, o)| (t, opts.orient, o));
            let c0 = fit_pairs(spec, pairs, sense, k0, opts.mu, term);
            zoomout_on_samples(
                spec,
                emb,
                &samples,
                pairs,
                sense,
                c0,
                k0,
                k_sel.max(k0),
                step,
                term,
            )
        })
        .collect();
    // The smallest start is preferred (low-frequency fits are the most robust on humans); a
    // larger one replaces it only when its score is lower by more than `switch_margin`.
    let mut best = 0;
    for (i, r) in runs.iter().enumerate().take(n_main).skip(1) {
        if r.score() < (1.0 - opts.switch_margin) * runs[best].score() {
            best = i;
        }
    }
    // The orientation tests' vertex normals and sample triangles, for a reflection's seeds
    // (a directed seed is a turn: nothing to prefer, no involution to test for).
    let triangles = (!directed).then(|| (vertex_normals(mesh), sample_triangles(mesh, &samples)));
    // The runs' reversed fractions, when a reflection may be preferred.
    let mut reversed: Option<Vec<f64>> = None;
    if let Some((normals, tri)) = triangles
        .as_ref()
        .filter(|_| opts.prefer_reflection > 0.0 && runs.len() > 1)
    {
        let rev: Vec<f64> = runs
            .iter()
            .map(|r| reversed_fraction(mesh, normals, &samples, tri, &r.t_s))
            .collect();
        let reversed = reversed.insert(rev);
        if reversed[best] < KEEPS {
            // The best-scoring start that reverses, under its own relation when one does;
            // the runs under the mirror's relation only when none does.
            let reflecting = |runs_of: std::ops::Range<usize>| {
                runs_of
                    .filter(|&i| {
                        reversed[i] > REVERSES
                            && runs[i].score() <= opts.prefer_reflection * runs[best].score()
                    })
                    .min_by(|&i, &j| runs[i].score().total_cmp(&runs[j].score()))
            };
            let alternative = reflecting(0..n_main).or_else(|| reflecting(n_main..runs.len()));
            if let Some(i) = alternative {
                notes.push(format!(
                    "{} keeps the orientation (reverses {:.2} of the sample triangles): \
                     {} reverses {:.2} and is taken instead (prefer_reflection {})",
                    names[best], reversed[best], names[i], reversed[i], opts.prefer_reflection
                ));
                tracing::info!(
                    from = starts[best],
                    to = starts[i],
                    "a reflection preferred over an orientation-keeping map"
                );
                best = i;
            }
        }
    }
    let mirrored = if starts.len() > n_main {
        format!(
            " (then {:?} again under the mirror's relation: their pairs' fit is closer to a turn's)",
            &starts[n_main..]
        )
    } else {
        String::new()
    };
    notes.push(format!(
        "zoomout k_init {:?}{mirrored} → {k_sel} (selection) → {kf}, step {step}, on {} samples; pair violation + distortion {:?}; chose {}",
        &starts[..n_main],
        samples.len(),
        runs.iter().map(|r| (r.score() * 1e4).round() / 1e4).collect::<Vec<_>>(),
        names[best]
    ));
    tracing::debug!(
        seconds = t0.elapsed().as_secs_f64(),
        "zoomout selection runs"
    );
    Start {
        samples,
        starts,
        names,
        runs,
        best,
        reversed,
        triangles,
        k_sel,
        notes,
    }
}

/// Refines the chosen start to the dense map, trying the other starts when it tears, then
/// flipped starts when it leaves a limb on its own side (`flip.rs`; the second half of
/// [`dense_map`]).
pub fn refine_start(seed: &Seed<'_>, start: Start) -> DenseMap {
    let Seed {
        mesh,
        spec,
        emb,
        mass,
        pairs,
        sense,
        orient,
        opts,
        genus,
        graph,
    } = *seed;
    let Start {
        samples,
        starts,
        names,
        runs,
        best,
        reversed,
        triangles,
        k_sel,
        mut notes,
    } = start;
    let kf = opts.k_final.clamp(1, spec.k);
    let ops = orient.filter(|o| opts.orient > 0.0 && kf <= o.k);
    let mut runs: Vec<Option<Candidate>> = runs.into_iter().map(Some).collect();
    let chosen = runs[best].take().expect("one candidate at least");
    let chosen_t_s = chosen.t_s.clone();
    let chosen_c = chosen.c.clone();
    let k_c = chosen.k;
    let ctx = Refine {
        mesh,
        spec,
        emb,
        mass,
        samples: &samples,
        triangles: triangles
            .as_ref()
            .map(|(n, t)| (n.as_slice(), t.as_slice())),
        graph,
        pairs,
        sense,
        ops,
        opts,
    };
    let out = refine(&ctx, chosen, k_sel.max(starts[best]), &mut notes);
    // The map kept, and the `C` of the start it was refined from (the chosen one's unless
    // `least_torn` took another start's map), which the flipped starts negate.
    let (out, kept_start) = if opts.tear > 0.0 {
        let others = Others {
            runs,
            starts: &starts,
            names: &names,
            chosen: best,
            chosen_t_s: &chosen_t_s,
            chosen_c: &chosen_c,
            reversed: reversed.as_deref(),
            k_sel,
        };
        least_torn(&ctx, out, others, &mut notes)
    } else {
        (out, None)
    };
    let from = kept_start.unwrap_or(Origin {
        c: chosen_c,
        k: k_c,
        k_init: starts[best],
    });
    let mut out = super::flip::unflip(&ctx, out, from, k_sel, genus, &mut notes);
    out.notes = notes;
    out
}

/// The selection runs not refined yet, for [`least_torn`].
struct Others<'a> {
    /// The selection runs; the chosen one's slot is empty.
    runs: Vec<Option<Candidate>>,
    /// Their `k_init` sizes.
    starts: &'a [usize],
    /// Their names in the notes.
    names: &'a [String],
    /// Index of the chosen run.
    chosen: usize,
    /// The chosen run's samples' map.
    chosen_t_s: &'a [u32],
    /// The chosen run's `C` (`(k, k)` with `k = max(k_sel, its k_init)`, column-major).
    chosen_c: &'a [f64],
    /// The runs' reversed fractions of the sample triangles, when measured.
    reversed: Option<&'a [f64]>,
    /// Size at which the runs were compared.
    k_sel: usize,
}

/// `out` (the chosen start's dense map), or the map of another start that tears less than
/// [`TEAR_GAIN`] of it, or tears less and is less distorted than `zoomout.tear_distortion` of
/// it, when `out` tears more than `zoomout.tear` of the edges (`tear.rs`).
/// Each other start whose samples' map differs, and whose `C` moved at least
/// `zoomout.same_start` from the chosen one's, is refined in turn (a reflection's only by
/// starts that reverse the orientation too), and each taken in turn replaces the kept map.
/// Returns the kept map and, when it is another start's, that start.
/// What was done is appended to `notes`.
fn least_torn(
    ctx: &Refine<'_>,
    mut out: DenseMap,
    others: Others<'_>,
    notes: &mut Vec<String>,
) -> (DenseMap, Option<Origin>) {
    let torn = torn_fraction(ctx.mesh, &out.map, TEAR_LENGTH);
    if torn <= ctx.opts.tear {
        return (out, None);
    }
    let Others {
        runs,
        starts,
        names,
        chosen,
        chosen_t_s,
        chosen_c,
        reversed,
        k_sel,
    } = others;
    let mut kept = torn;
    let dist = |m: &DenseMap| {
        let m: Vec<i32> = m.map.iter().map(|&t| t as i32).collect();
        super::symmetries::whole_distortion(ctx.emb, &m)
    };
    // The kept map's distortion, measured when the first alternative is refined.
    let mut kept_d: Option<f64> = None;
    // The start of the kept map, when it is not the chosen one.
    let mut kept_start = None;
    let mut tried = Vec::new();
    for (i, r) in runs.into_iter().enumerate() {
        let Some(r) = r else { continue };
        let reflection_kept = reversed.is_none_or(|k| k[i] > REVERSES || k[chosen] <= REVERSES);
        if r.t_s == chosen_t_s || !reflection_kept {
            continue;
        }
        let moved = c_distance(&r.c, chosen_c);
        if moved < ctx.opts.same_start {
            tried.push(format!("{} not refined: its C moved {moved:.3}", names[i]));
            continue;
        }
        let mut alt_notes = Vec::new();
        let alt_start = Origin {
            c: r.c.clone(),
            k: r.k,
            k_init: starts[i],
        };
        let alt = refine(ctx, r, k_sel.max(starts[i]), &mut alt_notes);
        let t = torn_fraction(ctx.mesh, &alt.map, TEAR_LENGTH);
        let d = dist(&alt);
        let kd = *kept_d.get_or_insert_with(|| dist(&out));
        tried.push(format!(
            "{} (C moved {moved:.3}) refined, tears {t:.4}, distortion {d:.4} (kept {kd:.4})",
            names[i]
        ));
        let by_tear = t < TEAR_GAIN * kept;
        if by_tear || (t < kept && d < ctx.opts.tear_distortion * kd) {
            kept = t;
            kept_d = Some(d);
            out = alt;
            kept_start = Some(alt_start);
            notes.push(if by_tear {
                format!("{} taken instead: its map tears {t:.4}", names[i])
            } else {
                format!(
                    "{} taken instead: its map tears {t:.4} and its distortion {d:.4} is \
                     under tear_distortion {} × the kept map's",
                    names[i], ctx.opts.tear_distortion
                )
            });
            notes.extend(alt_notes);
        }
    }
    notes.push(format!(
        "the map tears {torn:.4} of the edges (above tear {}): {}; kept the one that tears {kept:.4}",
        ctx.opts.tear,
        if tried.is_empty() {
            "no other start to refine".to_string()
        } else {
            format!("other starts: {}", tried.join(", "))
        }
    ));
    tracing::info!(torn, kept, "a torn map: other ZoomOut starts refined");
    (out, kept_start)
}

/// `‖a − b‖_F / √k` for two `(k, k)` matrices of the same size (any order), or infinity when
/// their sizes differ.
fn c_distance(a: &[f64], b: &[f64]) -> f64 {
    if a.len() != b.len() || a.is_empty() {
        return f64::INFINITY;
    }
    let k = (a.len() as f64).sqrt();
    let ss: f64 = a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum();
    ss.sqrt() / k.sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bdm::{biharmonic_embedding, BdmOptions};
    use crate::eigs::{eigs, EigsOptions};
    use crate::fmap::symmetries::vertex_areas;
    use crate::laplacian::{cotan_laplacian, LaplacianOptions};
    use crate::shapes::creature;

    /// Fraction of the vertices `map` sends within 5 % of the diameter (biharmonic) of their
    /// image under `truth`.
    fn agreement(emb: &Embedding, map: &[u32], truth: &[u32]) -> f64 {
        let near = map
            .iter()
            .zip(truth)
            .filter(|&(&a, &b)| emb.dist(a as usize, b as usize) < 0.05 * emb.diameter)
            .count();
        near as f64 / map.len() as f64
    }

    #[test]
    fn a_swap_seed_whose_fit_is_closer_to_a_turn_is_also_run_under_the_mirrors_relation() {
        // The creature's mirror pairs on the body, outnumbered by pairs of the half turn
        // about the vertical axis on the legs (front left ↔ back right, front right ↔ back
        // left): the pairs' plain fit is closer to a turn's relation on every start, as the
        // votes of SCAPE's held-out mesh014 were.
        let c = creature(0.05);
        let mesh = &c.mesh;
        let ops = cotan_laplacian(mesh, &LaplacianOptions::default()).unwrap();
        let eopts = EigsOptions {
            k: 60,
            ..Default::default()
        };
        let spec = eigs(&ops, &eopts, faer::Par::Seq).unwrap();
        let emb = biharmonic_embedding(&spec, &BdmOptions::default()).unwrap();
        let areas = vertex_areas(mesh);
        let total: f64 = areas.iter().sum();
        let mass: Vec<f64> = areas.iter().map(|a| a / total).collect();
        let n = mesh.n_verts();
        let mut pairs: Vec<[u32; 2]> = (0..n)
            .filter(|&v| v % 60 == 0 && c.leg[v].is_none() && c.mirror[v] as usize != v)
            .map(|v| [v as u32, c.mirror[v]])
            .collect();
        for turn in c
            .partial
            .iter()
            .filter(|p| p.name == "front_left<->back_right" || p.name == "front_right<->back_left")
        {
            pairs.extend(
                (0..n)
                    .filter(|&v| v % 3 == 0 && turn.map[v] >= 0)
                    .map(|v| [v as u32, turn.map[v] as u32]),
            );
        }
        let opts = ZoomOutOptions {
            k_final: 36,
            dense_sizes: vec![52, 60],
            ..Default::default()
        };
        let map = global_map(mesh, &spec, &emb, &mass, &pairs, &opts);
        assert!(
            map.notes
                .iter()
                .any(|s| s.ends_with("under the mirror's relation")),
            "the mirror's run was not the one chosen: {:#?}",
            map.notes
        );
        let mirrored = agreement(&emb, &map.map, &c.mirror);
        assert!(
            mirrored > 0.7,
            "the map is the mirror on {mirrored:.3} of the vertices"
        );
        // Without a reflection to prefer, the starts' own relation gives a turn.
        let off = ZoomOutOptions {
            prefer_reflection: 0.0,
            ..opts
        };
        let turned = agreement(
            &emb,
            &global_map(mesh, &spec, &emb, &mass, &pairs, &off).map,
            &c.mirror,
        );
        assert!(
            turned < 0.1,
            "without it the map is the mirror on {turned:.3} of the vertices"
        );
    }

    #[test]
    fn c_distance_is_the_root_mean_square_entry_change_on_the_scale_of_an_orthogonal_c() {
        let k = 36;
        let eye: Vec<f64> = (0..k * k)
            .map(|i| f64::from(u8::from(i % (k + 1) == 0)))
            .collect();
        let minus: Vec<f64> = eye.iter().map(|x| -x).collect();
        assert_eq!(c_distance(&eye, &eye), 0.0);
        // I and −I, the two orthogonal maps farthest apart: every diagonal entry moves by 2.
        assert!((c_distance(&eye, &minus) - 2.0).abs() < 1e-12);
        // A swap of two basis functions moves four entries by 1: √4 / √k.
        let mut swap = eye.clone();
        swap[0] = 0.0;
        swap[k + 1] = 0.0;
        swap[1] = 1.0;
        swap[k] = 1.0;
        assert!((c_distance(&eye, &swap) - 2.0 / (k as f64).sqrt()).abs() < 1e-12);
        assert_eq!(c_distance(&eye, &eye[..(k - 1) * (k - 1)]), f64::INFINITY);
    }
}
