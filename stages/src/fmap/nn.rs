//! Nearest neighbours among rows of a spectral embedding: exact by blocked matrix products
//! (`‖q − x‖² = ‖x‖² − 2 q·x + const`), or by greedy descent over the mesh graph from a
//! good start, for meshes too large for the `O(q · t · d)` exact search.

use faer::linalg::matmul::matmul;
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
/// (`(t, d)` row-major), exactly (lowest index on ties).
pub fn nearest_rows(queries: &[f64], targets: &[f64], d: usize) -> Vec<u32> {
    let t = targets.len() / d;
    let x = Mat::<f64>::from_fn(t, d, |i, j| targets[i * d + j]);
    let x2: Vec<f64> = (0..t)
        .map(|i| sq_norm(&targets[i * d..(i + 1) * d]))
        .collect();
    const B: usize = 128;
    let mut out = vec![0u32; queries.len() / d];
    out.par_chunks_mut(B)
        .zip(queries.par_chunks(B * d))
        .for_each(|(dst, qs)| {
            let b = dst.len();
            let q = Mat::<f64>::from_fn(d, b, |j, i| qs[i * d + j]);
            // (t, b): column i holds x_j · q_i for every target j, contiguous.
            let mut g = Mat::<f64>::zeros(t, b);
            matmul(
                g.as_mut(),
                Accum::Replace,
                x.as_ref(),
                q.as_ref(),
                1.0,
                Par::Seq,
            );
            for (i, o) in dst.iter_mut().enumerate() {
                let col = g.col(i).try_as_col_major().expect("contiguous").as_slice();
                let mut best = (f64::INFINITY, 0u32);
                for (j, (&xj, &gj)) in x2.iter().zip(col).enumerate() {
                    let s = xj - 2.0 * gj;
                    if s < best.0 {
                        best = (s, j as u32);
                    }
                }
                *o = best.1;
            }
        });
    out
}

/// Greedy descent: from each start in `starts`, move to the neighbour whose row of `targets`
/// (`(n_verts, d)` row-major) is nearest to `query` until none is nearer; the best end point.
pub fn descend(graph: &EdgeGraph, targets: &[f64], d: usize, query: &[f64], starts: &[u32]) -> u32 {
    let dist = |v: u32| sq_dist(&targets[v as usize * d..(v as usize + 1) * d], query);
    let mut best = (f64::INFINITY, starts.first().copied().unwrap_or(0));
    for &s in starts {
        let (mut cur, mut dc) = (s, dist(s));
        loop {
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

fn sq_norm(a: &[f64]) -> f64 {
    a.iter().map(|x| x * x).sum()
}
