//! Nearest neighbours among rows of a spectral embedding: exact by blocked matrix products
//! (`‖q − x‖² = ‖x‖² − 2 q·x + const`), or by greedy descent over the mesh graph from a
//! good start, for meshes too large for the `O(q · t · d)` exact search.

use faer::linalg::matmul::matmul;
use faer::reborrow::{Reborrow, ReborrowMut};
use faer::{Accum, Mat, Par};
use rayon::prelude::*;

use crate::bdm::sq_dist;
use crate::geodesic::EdgeGraph;
use crate::lanes::sq_dist_f32;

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
        // One product buffer per rayon task, not per block of queries (it is overwritten).
        .for_each_init(
            || Mat::<f32>::zeros(TB.min(t), QB),
            |g_all, (dst, qs)| {
                let b = dst.len();
                let qa = Mat::<f32>::from_fn(d + 1, b, |j, i| {
                    if j < d {
                        (-2.0 * qs[i * d + j]) as f32
                    } else {
                        1.0
                    }
                });
                let mut g = g_all.as_mut().subcols_mut(0, b);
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
            },
        );
    out
}

/// Greedy descent: from each start in `starts`, move to the neighbour whose row of `targets`
/// (`(n_verts, d)` row-major) is nearest to `query` until none is nearer; the best end point.
pub fn descend(graph: &EdgeGraph, targets: &[f64], d: usize, query: &[f64], starts: &[u32]) -> u32 {
    descend_by(graph, starts, |v| {
        sq_dist(&targets[v as usize * d..(v as usize + 1) * d], query)
    })
}

/// [`descend`] in single precision, on the leading `query.len()` columns of `targets`
/// (`(n_verts, stride)` row-major, `f32`): half the memory traffic, which is what the descent
/// costs on large meshes, and no copy of the leading columns when ZoomOut's sizes grow; like
/// [`nearest_rows`], only near-ties can end differently.
pub fn descend_f32(
    graph: &EdgeGraph,
    targets: &[f32],
    stride: usize,
    query: &[f32],
    starts: &[u32],
) -> u32 {
    let d = query.len();
    debug_assert!(d <= stride);
    descend_by(graph, starts, |v| {
        let row = v as usize * stride;
        sq_dist_f32(&targets[row..row + d], query) as f64
    })
}

/// The greedy descent over any squared distance to the query, `dist(v)`.
///
/// The greedy path from a vertex is determined by the vertex, so a start already passed by
/// an earlier path is skipped (it ends where that path ended), and each distance is computed
/// once: the starts are usually the images of neighbouring vertices, whose paths merge.
fn descend_by(graph: &EdgeGraph, starts: &[u32], mut raw: impl FnMut(u32) -> f64) -> u32 {
    SCRATCH.with_borrow_mut(|memo| {
        memo.clear();
        let mut passed: Vec<u32> = Vec::with_capacity(16);
        let mut best = (f64::INFINITY, starts.first().copied().unwrap_or(0));
        for &s in starts {
            if passed.contains(&s) {
                continue;
            }
            let (mut cur, mut dc) = (s, memo.get_or(s, &mut raw));
            loop {
                passed.push(cur);
                let mut next = (dc, cur);
                for &(w, _) in graph.neighbours(cur as usize) {
                    let dw = memo.get_or(w, &mut raw);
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
    })
}

thread_local! {
    /// One descent's distances, reused by every descent on the thread.
    static SCRATCH: std::cell::RefCell<Memo> = std::cell::RefCell::new(Memo::new());
}

/// Distances computed during one descent: a small open-addressing table keyed by vertex
/// (a descent touches a few dozen vertices), cleared in `O(touched)`.
struct Memo {
    keys: Vec<u32>,
    vals: Vec<f64>,
    used: Vec<usize>,
}

impl Memo {
    const SLOTS: usize = 512;
    /// Past this many entries, distances are computed without being kept (a descent that long
    /// is rare, and a fuller table would slow every lookup).
    const MAX_USED: usize = Self::SLOTS * 3 / 4;

    fn new() -> Self {
        Self {
            keys: vec![u32::MAX; Self::SLOTS],
            vals: vec![0.0; Self::SLOTS],
            used: Vec::with_capacity(Self::MAX_USED),
        }
    }

    fn clear(&mut self) {
        for &i in &self.used {
            self.keys[i] = u32::MAX;
        }
        self.used.clear();
    }

    /// The kept distance of `v`, or `raw(v)`, kept while there is room.
    fn get_or(&mut self, v: u32, raw: &mut impl FnMut(u32) -> f64) -> f64 {
        let mut i = (v.wrapping_mul(0x9E37_79B1) >> 23) as usize % Self::SLOTS;
        loop {
            match self.keys[i] {
                k if k == v => return self.vals[i],
                u32::MAX => break,
                _ => i = (i + 1) % Self::SLOTS,
            }
        }
        let x = raw(v);
        if self.used.len() < Self::MAX_USED {
            self.keys[i] = v;
            self.vals[i] = x;
            self.used.push(i);
        }
        x
    }
}

/// The smallest entry and its first index (`(∞, 0)` when none is below ∞).
///
/// Two vectorizable passes: lane-wise minima over chunks of 16, then the first chunk holding
/// the minimum (an OR of 16 compares per chunk, stopping at that chunk; half a pass on
/// average), searched in full. Tracking indices in the first pass, or one early-exit scan,
/// does not vectorize: this search is most of ZoomOut's time on the samples.
fn argmin(col: &[f32]) -> (f32, usize) {
    const L: usize = 16;
    let mut lanes = [f32::INFINITY; L];
    let chunks = col.chunks_exact(L);
    let rest = chunks.remainder();
    for c in chunks.clone() {
        for (l, &x) in lanes.iter_mut().zip(c) {
            *l = if x < *l { x } else { *l };
        }
    }
    let m = lanes
        .iter()
        .chain(rest)
        .fold(f32::INFINITY, |a, &b| if b < a { b } else { a });
    for (i, c) in chunks.enumerate() {
        if c.iter().fold(false, |hit, &x| hit | (x == m)) {
            let j = c.iter().position(|&x| x == m).unwrap_or(0);
            return (m, i * L + j);
        }
    }
    let offset = col.len() - rest.len();
    (
        m,
        rest.iter().position(|&x| x == m).map_or(0, |j| offset + j),
    )
}

fn sq_norm(a: &[f64]) -> f64 {
    a.iter().map(|x| x * x).sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes::icosphere;

    /// Vertex positions of a sphere as a 3-column embedding, and points on the sphere as
    /// queries: the squared distance to a point of the sphere has no local minimum on the
    /// mesh graph but the nearest vertex, so the descent must find the exhaustive answer.
    #[test]
    fn descent_finds_the_exhaustive_nearest_vertex_on_a_sphere() {
        let mesh = icosphere(4);
        let graph = EdgeGraph::new(&mesh);
        let targets: Vec<f64> = mesh.positions.iter().flatten().copied().collect();
        let t32: Vec<f32> = targets.iter().map(|&x| x as f32).collect();
        let queries: Vec<f64> = (0..200)
            .flat_map(|i| {
                let (a, b) = (i as f64 * 0.7, i as f64 * 1.3);
                [a.cos() * b.sin(), a.sin() * b.sin(), b.cos()]
            })
            .collect();
        let exact = nearest_rows(&queries, &targets, 3);
        for (q, &want) in queries.chunks(3).zip(&exact) {
            // Start far away (vertex 0) and from two starts, one repeated.
            assert_eq!(descend(&graph, &targets, 3, q, &[0]), want);
            assert_eq!(descend(&graph, &targets, 3, q, &[0, 5, 0]), want);
            let q32: Vec<f32> = q.iter().map(|&x| x as f32).collect();
            assert_eq!(descend_f32(&graph, &t32, 3, &q32, &[7]), want);
            // The same rows with two trailing columns that the search must not read.
            let wide: Vec<f32> = t32
                .chunks(3)
                .flat_map(|r| [r[0], r[1], r[2], 9.0, -9.0])
                .collect();
            assert_eq!(descend_f32(&graph, &wide, 5, &q32, &[7]), want);
        }
    }

    #[test]
    fn argmin_is_the_first_smallest_entry() {
        for len in [0, 1, 5, 16, 17, 33, 100, 1500] {
            for rep in [1, 3, 7] {
                // Values with many repeats, so ties across lanes and the remainder occur.
                let col: Vec<f32> = (0..len)
                    .map(|i| ((i * 37 + rep) % (11 * rep)) as f32)
                    .collect();
                let want = col
                    .iter()
                    .enumerate()
                    .fold(
                        (f32::INFINITY, 0),
                        |b, (i, &x)| if x < b.0 { (x, i) } else { b },
                    );
                assert_eq!(argmin(&col), want, "len {len}, rep {rep}");
            }
        }
        assert_eq!(argmin(&[f32::INFINITY; 20]), (f32::INFINITY, 0));
    }

    #[test]
    fn a_descent_longer_than_the_memo_still_ends_at_the_minimum() {
        // A 100 × 100 grid, from one corner towards a point beyond the opposite one: the descent
        // crosses the grid, touching more vertices than the memo keeps.
        let mesh = crate::shapes::square_patch(100);
        let graph = EdgeGraph::new(&mesh);
        let targets: Vec<f64> = mesh.positions.iter().flatten().copied().collect();
        let far = [5.0, 5.0, 0.0];
        let want = nearest_rows(&far, &targets, 3)[0];
        let touched = std::cell::Cell::new(0);
        let end = descend_by(&graph, &[0], |v| {
            touched.set(touched.get() + 1);
            sq_dist(&targets[v as usize * 3..v as usize * 3 + 3], &far)
        });
        assert_eq!(end, want);
        assert!(
            touched.get() > Memo::MAX_USED,
            "{} distances",
            touched.get()
        );
    }
}
