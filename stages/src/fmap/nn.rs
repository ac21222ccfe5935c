//! Nearest neighbours among rows of a spectral embedding: exact by blocked matrix products
//! (`‖q − x‖² = ‖x‖² − 2 q·x + const`), or by greedy descent over the mesh graph from a
//! good start, for meshes too large for the `O(q · t · d)` exact search.

use faer::linalg::matmul::matmul;
use faer::reborrow::{Reborrow, ReborrowMut};
use faer::{Accum, Mat, Par};
use rayon::prelude::*;

use crate::bdm::sq_dist;
use crate::geodesic::EdgeGraph;

/// Rows of the `(n, d)` column-major `src` (only the first `d` of its `ncols` columns),
/// gathered as `(rows.len(), d)` row-major. `rows = None` takes all rows.
pub fn gather_rows(src: &[f64], n: usize, d: usize, rows: Option<&[u32]>) -> Vec<f64> {
    let count = rows.map_or(n, <[u32]>::len);
    let mut out = vec![0.0; count * d];
    out.par_chunks_mut(d).enumerate().for_each(|(i, row)| {
        let v = rows.map_or(i, |r| r[i] as usize);
        for (c, x) in row.iter_mut().enumerate() {
            *x = src[c * n + v];
        }
    });
    out
}

/// For each row of `queries` (`(q, d)` row-major), the index of the nearest row of `targets`
/// (`(t, d)` row-major), exhaustively (lowest index on ties).
///
/// One product per tile gives `‖x_j‖² − 2 x_j·q_i` for a tile of targets and a block of
/// queries: `[x_j, ‖x_j‖²] · [−2 q_i; 1]`. Tiles are sized so the product stays in cache.
/// The products run in single precision (twice the SIMD width of `f64`; this search is most
/// of ZoomOut's time): the comparison is then exact up to a relative `≈ 1e-7 · ‖x‖²`, so
/// only neighbours closer than that to a tie can swap, which changes no map measurably.
pub fn nearest_rows(queries: &[f64], targets: &[f64], d: usize) -> Vec<u32> {
    const QB: usize = 64;
    const TB: usize = 2048;
    let t = targets.len() / d;
    let norms: Vec<f64> = targets.chunks(d).map(sq_norm).collect();
    let xa = Mat::<f32>::from_fn(t, d + 1, |i, j| {
        (if j < d { targets[i * d + j] } else { norms[i] }) as f32
    });
    let mut out = vec![0u32; queries.len() / d];
    out.par_chunks_mut(QB)
        .zip(queries.par_chunks(QB * d))
        .for_each(|(dst, qs)| {
            let b = dst.len();
            let qa = Mat::<f32>::from_fn(d + 1, b, |j, i| {
                if j < d {
                    (-2.0 * qs[i * d + j]) as f32
                } else {
                    1.0
                }
            });
            let mut g = Mat::<f32>::zeros(TB.min(t), b);
            let mut best = vec![(f32::INFINITY, 0u32); b];
            for t0 in (0..t).step_by(TB) {
                let tl = TB.min(t - t0);
                let mut gv = g.as_mut().subrows_mut(0, tl);
                matmul(
                    gv.rb_mut(),
                    Accum::Replace,
                    xa.as_ref().subrows(t0, tl),
                    qa.as_ref(),
                    1.0,
                    Par::Seq,
                );
                for (i, bi) in best.iter_mut().enumerate() {
                    let col = gv
                        .rb()
                        .col(i)
                        .try_as_col_major()
                        .expect("contiguous")
                        .as_slice();
                    let (s, j) = argmin(col);
                    if s < bi.0 {
                        *bi = (s, (t0 + j) as u32);
                    }
                }
            }
            for (o, bi) in dst.iter_mut().zip(&best) {
                *o = bi.1;
            }
        });
    out
}

/// Greedy descent: from each start in `starts`, move to the neighbour whose row of `targets`
/// (`(n_verts, d)` row-major) is nearest to `query` until none is nearer; the best end point.
pub fn descend(graph: &EdgeGraph, targets: &[f64], d: usize, query: &[f64], starts: &[u32]) -> u32 {
    descend_by(graph, starts, |v| {
        sq_dist(&targets[v as usize * d..(v as usize + 1) * d], query)
    })
}

/// [`descend`] in single precision (`targets` `(n_verts, d)` and `query` `(d,)` as `f32`):
/// half the memory traffic, which is what the descent costs on large meshes; like
/// [`nearest_rows`], only near-ties can end differently.
pub fn descend_f32(
    graph: &EdgeGraph,
    targets: &[f32],
    d: usize,
    query: &[f32],
    starts: &[u32],
) -> u32 {
    descend_by(graph, starts, |v| {
        targets[v as usize * d..(v as usize + 1) * d]
            .iter()
            .zip(query)
            .map(|(a, b)| (a - b) * (a - b))
            .sum::<f32>() as f64
    })
}

/// The greedy descent over any squared distance to the query, `dist(v)`.
///
/// The greedy path from a vertex is determined by the vertex, so a start already passed by
/// an earlier path is skipped (it ends where that path ended), and each distance is computed
/// once: the starts are usually the images of neighbouring vertices, whose paths merge.
fn descend_by(graph: &EdgeGraph, starts: &[u32], mut raw: impl FnMut(u32) -> f64) -> u32 {
    let mut known: Vec<(u32, f64)> = Vec::with_capacity(64);
    let mut dist = |v: u32| match known.iter().find(|e| e.0 == v) {
        Some(&(_, x)) => x,
        None => {
            let x = raw(v);
            known.push((v, x));
            x
        }
    };
    let mut passed: Vec<u32> = Vec::with_capacity(16);
    let mut best = (f64::INFINITY, starts.first().copied().unwrap_or(0));
    for &s in starts {
        if passed.contains(&s) {
            continue;
        }
        let (mut cur, mut dc) = (s, dist(s));
        loop {
            passed.push(cur);
            let mut next = (dc, cur);
            for &(w, _) in graph.neighbours(cur as usize) {
                let dw = dist(w);
                if dw < next.0 {
                    next = (dw, w);
                }
            }
            if next.1 == cur {
                break;
            }
            (dc, cur) = next;
        }
        if dc < best.0 {
            best = (dc, cur);
        }
    }
    best.1
}

/// The smallest entry and its first index (`(∞, 0)` when none is below ∞). Lane-wise minima
/// over chunks of 16 (vectorizable), then one search for the first position of the minimum.
fn argmin(col: &[f32]) -> (f32, usize) {
    let mut lanes = [f32::INFINITY; 16];
    let chunks = col.chunks_exact(16);
    let rest = chunks.remainder();
    for c in chunks {
        for (l, &x) in lanes.iter_mut().zip(c) {
            *l = if x < *l { x } else { *l };
        }
    }
    let m = lanes
        .iter()
        .chain(rest)
        .fold(f32::INFINITY, |a, &b| if b < a { b } else { a });
    (m, col.iter().position(|&x| x == m).unwrap_or(0))
}

fn sq_norm(a: &[f64]) -> f64 {
    a.iter().map(|x| x * x).sum()
}
