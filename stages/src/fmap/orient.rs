//! Orientation operators in the functional basis (Ren, Poulenard, Wonka & Ovsjanikov 2018,
//! "Continuous and orientation-preserving correspondences via functional maps", §4).
//!
//! For a function `f` on the surface, `D_f(g) = ⟨n × ∇f, ∇g⟩` (`n` the outward unit normal,
//! `n ×` the quarter turn in the tangent plane). The differential of a map that keeps the
//! orientation commutes with the quarter turn, that of one that reverses it anticommutes, so
//! `D_{f∘T}(g∘T) = ±D_f(g)∘T`. With `f` invariant under the symmetry (`f∘T = f`: here the heat
//! kernel signature, which every isometry keeps) and `C` the pull-back in the basis
//! (`Φ C ≈ Π_T Φ`, the convention of `fit.rs`), the reduced operator `D̂_f = Φᵀ M D_f Φ`
//! (`(k, k)`) satisfies
//!
//! - `D̂_f C + C D̂_f = 0` for a reflection (it reverses the orientation),
//! - `D̂_f C − C D̂_f = 0` for a rotation (it keeps it).
//!
//! A map that is a reflection on most of a body and a half turn on its torso satisfies
//! neither; the fits of `fit_oriented` pull it towards the one its seed chose.

use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatRef, Par};
use rayon::prelude::*;

use crate::eigs::Spectrum;
use crate::mesh::{cross, dot, sub, Mesh};

/// Heat kernel signatures the operators are built on: this many time scales, log-spaced
/// between `4 ln 10 / λ_max` and `4 ln 10 / λ_1` (Sun, Ovsjanikov & Guibas 2009).
/// Sensitivity: `docs/sensitivity.md` § Constants of the fmap stage.
pub const HKS_SCALES: usize = 4;
/// Eigenpairs the heat kernel signatures are summed over (the descriptors' `k`).
const HKS_K: usize = 100;

/// Whether a map keeps or reverses the orientation: the sign of the operators' relation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Orient {
    /// A reflection: `D̂ C + C D̂ = 0`.
    Reverses,
    /// A rotation: `D̂ C − C D̂ = 0`.
    Keeps,
}

impl Orient {
    fn sign(self) -> f64 {
        match self {
            Orient::Reverses => 1.0,
            Orient::Keeps => -1.0,
        }
    }
}

/// The reduced operators `D̂_f` of the heat kernel signatures, each `(k, k)` column-major and
/// scaled to `‖D̂_f‖²_F = k` (the squared norm of an orthogonal `C`), so a weight on them is
/// free of the mesh's size and units.
#[derive(Clone, Debug)]
pub struct OrientationOps {
    /// Their size.
    pub k: usize,
    /// One per heat kernel scale.
    pub ops: Vec<Vec<f64>>,
}

/// The heat kernel signatures of [`HKS_SCALES`] scales, each `(n_verts,)`.
fn heat_signatures(spec: &Spectrum) -> Vec<Vec<f64>> {
    let (n, k) = (spec.n_verts, spec.k.min(HKS_K));
    if k < 2 {
        return Vec::new();
    }
    let (l1, lmax) = (spec.evals[1].max(1e-12), spec.evals[k - 1].max(1e-12));
    let (t_lo, t_hi) = ((4.0 * 10f64.ln() / lmax).ln(), (4.0 * 10f64.ln() / l1).ln());
    (0..HKS_SCALES)
        .map(|s| {
            let t = (t_lo + (t_hi - t_lo) * s as f64 / (HKS_SCALES - 1).max(1) as f64).exp();
            let mut h = vec![0.0; n];
            for i in 1..k {
                let e = (-spec.evals[i] * t).exp();
                let col = &spec.evecs[i * n..(i + 1) * n];
                h.iter_mut().zip(col).for_each(|(h, &p)| *h += e * p * p);
            }
            h
        })
        .collect()
}

/// `D̂_f` at size `k` (clamped to the spectrum) for the heat kernel signatures of `spec` on
/// `mesh` (the mesh the spectrum was computed on).
///
/// Per triangle, with `N = (p₁ − p₀) × (p₂ − p₀)` and `e_c` the edge opposite corner `c`
/// (counter-clockwise), the gradient of the hat function of corner `c` is `N × e_c / |N|²`;
/// `⟨n × ∇f, ∇φ_j⟩` is constant on the triangle and integrated against the mean of `φ_i`
/// over it. `O(n_faces · k + n_verts · k²)` per signature.
pub fn orientation_ops(mesh: &Mesh, spec: &Spectrum, k: usize) -> OrientationOps {
    let (n, k) = (spec.n_verts, k.clamp(1, spec.k));
    let x = super::nn::gather_rows(&spec.evecs, n, k, None);
    let ops = heat_signatures(spec)
        .par_iter()
        .map(|f| {
            // Y = M D_f Φ, `(n, k)` row-major.
            let mut y = vec![0.0; n * k];
            let mut row = vec![0.0; k];
            for face in &mesh.faces {
                let v = face.map(|i| i as usize);
                let p = v.map(|i| mesh.positions[i]);
                let e = [sub(p[2], p[1]), sub(p[0], p[2]), sub(p[1], p[0])];
                let nn = cross(e[2], sub(p[2], p[0]));
                let n2 = dot(nn, nn);
                if n2 <= 0.0 {
                    continue;
                }
                let g = e.map(|ec| scale(cross(nn, ec), 1.0 / n2));
                let grad_f = (0..3).fold([0.0; 3], |acc, c| add(acc, scale(g[c], f[v[c]])));
                let turned = scale(cross(nn, grad_f), 1.0 / n2.sqrt());
                let s = g.map(|gc| dot(turned, gc));
                let w = n2.sqrt() / 2.0 / 3.0;
                row.iter_mut().enumerate().for_each(|(j, r)| {
                    *r = w
                        * (s[0] * x[v[0] * k + j]
                            + s[1] * x[v[1] * k + j]
                            + s[2] * x[v[2] * k + j]);
                });
                for &u in &v {
                    y[u * k..(u + 1) * k]
                        .iter_mut()
                        .zip(&row)
                        .for_each(|(a, b)| *a += b);
                }
            }
            // D̂ = Φᵀ Y.
            let mut d = Mat::<f64>::zeros(k, k);
            matmul(
                d.as_mut(),
                Accum::Replace,
                MatRef::from_column_major_slice(&x, k, n),
                MatRef::from_column_major_slice(&y, k, n).transpose(),
                1.0,
                Par::Seq,
            );
            let norm = d.norm_l2();
            let s = if norm > 0.0 {
                (k as f64).sqrt() / norm
            } else {
                0.0
            };
            (0..k)
                .flat_map(|j| (0..k).map(move |i| (i, j)))
                .map(|(i, j)| d[(i, j)] * s)
                .collect()
        })
        .collect();
    OrientationOps { k, ops }
}

/// The leading `(k, k)` block of every operator.
fn leading(ops: &OrientationOps, k: usize) -> Vec<Mat<f64>> {
    let kr = ops.k;
    ops.ops
        .iter()
        .map(|d| Mat::from_fn(k, k, |i, j| d[j * kr + i]))
        .collect()
}

/// How far `c` (`(k, k)` column-major, `k ≤ ops.k`) is from the relation of `sense`:
/// `Σ_f ‖D̂ C ± C D̂‖ / Σ_f (‖D̂ C‖ + ‖C D̂‖)` over the leading blocks, in `[0, 1]`. The identity
/// has 1 for [`Orient::Reverses`] and 0 for [`Orient::Keeps`].
pub fn orientation_residual(ops: &OrientationOps, c: &[f64], k: usize, sense: Orient) -> f64 {
    let cm = Mat::<f64>::from_fn(k, k, |i, j| c[j * k + i]);
    let (mut num, mut den) = (0.0, 0.0);
    for d in leading(ops, k) {
        let (dc, cd) = (&d * &cm, &cm * &d);
        num += (&dc + sense.sign() * &cd).norm_l2();
        den += dc.norm_l2() + cd.norm_l2();
    }
    if den > 0.0 {
        num / den
    } else {
        0.0
    }
}

/// The sense whose relation `c` satisfies best (`Reverses` on a tie).
pub fn closer_sense(ops: &OrientationOps, c: &[f64], k: usize) -> Orient {
    let rev = orientation_residual(ops, c, k, Orient::Reverses);
    let keep = orientation_residual(ops, c, k, Orient::Keeps);
    if keep < rev {
        Orient::Keeps
    } else {
        Orient::Reverses
    }
}

/// [`super::fit::fit_rows`] with the orientation term: `C` minimizes
///
/// `Σ_v w_v ‖a_v C − b_v‖² / t + μ-term + (weight / n_f) Σ_f ‖D̂_f C ± C D̂_f‖²`
///
/// with `t = tr(AᵀWA) / k` (so `weight` is free of the rows' count and scale) and the sign of
/// `sense`. Solved by conjugate gradients on the normal equations, preconditioned by their
/// diagonal and started from the fit without the term. `a`, `b` `(r, k)` row-major, `w`
/// `(r,)`, `evals` `(k,)`; `k ≤ ops.k`.
#[allow(clippy::too_many_arguments)]
pub fn fit_oriented(
    a: &[f64],
    b: &[f64],
    w: &[f64],
    evals: &[f64],
    k: usize,
    mu: f64,
    ops: &OrientationOps,
    weight: f64,
    sense: Orient,
) -> Vec<f64> {
    let start = super::fit::fit_rows(a, b, w, evals, k, mu);
    let ds = leading(ops, k);
    if weight <= 0.0 || ds.is_empty() {
        return start;
    }
    let r = w.len();
    let sw: Vec<f64> = w.iter().map(|x| x.sqrt()).collect();
    let am = Mat::<f64>::from_fn(r, k, |i, j| a[i * k + j] * sw[i]);
    let bm = Mat::<f64>::from_fn(r, k, |i, j| b[i * k + j] * sw[i]);
    let g = am.transpose() * &am;
    let t = ((0..k).map(|i| g[(i, i)]).sum::<f64>() / k as f64).max(1e-300);
    let g = &g * (1.0 / t);
    let rhs = (am.transpose() * &bm) * (1.0 / t);
    // The commutativity term of `fit_rows`, per entry: μ (λ_i − λ_j)² / λ_{k−1}².
    let scale = evals[k - 1].abs().max(1e-300);
    let lap = Mat::<f64>::from_fn(k, k, |i, j| {
        let dl = (evals[i] - evals[j]) / scale;
        mu * dl * dl + 1e-12
    });
    let (beta, s) = (weight / ds.len() as f64, sense.sign());
    let apply = |c: &Mat<f64>| -> Mat<f64> {
        let mut out = &g * c + Mat::from_fn(k, k, |i, j| lap[(i, j)] * c[(i, j)]);
        for d in &ds {
            let e = d * c + s * (c * d);
            out += beta * (d.transpose() * &e + s * (&e * d.transpose()));
        }
        out
    };
    let precond = Mat::<f64>::from_fn(k, k, |i, j| 1.0 / (g[(i, i)] + lap[(i, j)] + beta));
    let mut x = Mat::<f64>::from_fn(k, k, |i, j| start[j * k + i]);
    let mut res = &rhs - apply(&x);
    let mut z = Mat::from_fn(k, k, |i, j| res[(i, j)] * precond[(i, j)]);
    let mut p = z.clone();
    let inner = |u: &Mat<f64>, v: &Mat<f64>| -> f64 {
        (0..k)
            .map(|j| (0..k).map(|i| u[(i, j)] * v[(i, j)]).sum::<f64>())
            .sum()
    };
    let mut rz = inner(&res, &z);
    let tol = 1e-10 * inner(&rhs, &rhs).max(1e-300);
    for _ in 0..CG_ITERATIONS {
        if inner(&res, &res) <= tol {
            break;
        }
        let ap = apply(&p);
        let alpha = rz / inner(&p, &ap).max(1e-300);
        x += alpha * &p;
        res -= alpha * &ap;
        z = Mat::from_fn(k, k, |i, j| res[(i, j)] * precond[(i, j)]);
        let rz_next = inner(&res, &z);
        p = &z + (rz_next / rz.max(1e-300)) * &p;
        rz = rz_next;
    }
    (0..k)
        .flat_map(|j| (0..k).map(move |i| (i, j)))
        .map(|(i, j)| x[(i, j)])
        .collect()
}

/// At most this many conjugate-gradient steps per fit.
const CG_ITERATIONS: usize = 200;

fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

fn scale(a: [f64; 3], s: f64) -> [f64; 3] {
    [a[0] * s, a[1] * s, a[2] * s]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eigs::{eigs, EigsOptions};
    use crate::fmap::fit::{fit_map, fit_rows};
    use crate::fmap::nn::gather_rows;
    use crate::fmap::symmetries::vertex_areas;
    use crate::laplacian::{cotan_laplacian, LaplacianOptions};
    use crate::shapes::{creature, star};

    const K: usize = 36;

    fn spectrum(mesh: &Mesh) -> Spectrum {
        let ops = cotan_laplacian(mesh, &LaplacianOptions::default()).unwrap();
        let opts = EigsOptions {
            k: 60,
            ..Default::default()
        };
        eigs(&ops, &opts, faer::Par::Seq).unwrap()
    }

    /// `C` of the point map `map` on every vertex, at size `K`.
    fn pullback(mesh: &Mesh, spec: &Spectrum, map: &[u32]) -> Vec<f64> {
        let rows: Vec<u32> = (0..spec.n_verts as u32).collect();
        fit_map(
            &spec.evecs,
            spec.n_verts,
            &spec.evals,
            &vertex_areas(mesh),
            map,
            &rows,
            K,
            0.0,
        )
    }

    fn dist(a: &[f64], b: &[f64]) -> f64 {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).powi(2))
            .sum::<f64>()
            .sqrt()
    }

    #[test]
    fn the_operators_are_antisymmetric_and_scaled() {
        // ∫ φ_i ⟨n × ∇f, ∇φ_j⟩ = −∫ φ_j ⟨n × ∇f, ∇φ_i⟩ on a closed surface (n × ∇f is
        // divergence-free), exactly so for piecewise-linear functions.
        let c = creature(0.05);
        let spec = spectrum(&c.mesh);
        let ops = orientation_ops(&c.mesh, &spec, K);
        assert_eq!((ops.k, ops.ops.len()), (K, HKS_SCALES));
        for d in &ops.ops {
            let norm2: f64 = d.iter().map(|x| x * x).sum();
            assert!((norm2 - K as f64).abs() < 1e-9, "‖D‖² = {norm2}");
            let asym: f64 = (0..K)
                .flat_map(|j| (0..K).map(move |i| (i, j)))
                .map(|(i, j)| (d[j * K + i] + d[i * K + j]).powi(2))
                .sum::<f64>()
                .sqrt();
            assert!(asym < 1e-3 * norm2.sqrt(), "‖D + Dᵀ‖ = {asym}");
        }
    }

    /// The residuals of a shape's known map `map` in both relations, and the closer one.
    fn relations(mesh: &Mesh, map: &[u32]) -> (f64, f64, Orient) {
        let spec = spectrum(mesh);
        let ops = orientation_ops(mesh, &spec, K);
        let c = pullback(mesh, &spec, map);
        (
            orientation_residual(&ops, &c, K, Orient::Reverses),
            orientation_residual(&ops, &c, K, Orient::Keeps),
            closer_sense(&ops, &c, K),
        )
    }

    #[test]
    fn a_mirror_anticommutes_and_a_turn_commutes() {
        let c = creature(0.05);
        let (rev, keep, sense) = relations(&c.mesh, &c.mirror);
        assert!(
            rev < 0.1 && keep > 0.8 && sense == Orient::Reverses,
            "mirror: reverses {rev:.3}, keeps {keep:.3}"
        );
        let st = star(5, 0.04);
        let (rev, keep, sense) = relations(&st.mesh, &st.turn);
        assert!(
            keep < 0.1 && rev > 0.8 && sense == Orient::Keeps,
            "turn: reverses {rev:.3}, keeps {keep:.3}"
        );
        // The identity keeps the orientation exactly.
        let spec = spectrum(&c.mesh);
        let ops = orientation_ops(&c.mesh, &spec, K);
        let id: Vec<f64> = (0..K * K)
            .map(|i| f64::from(u8::from(i % (K + 1) == 0)))
            .collect();
        assert!((orientation_residual(&ops, &id, K, Orient::Reverses) - 1.0).abs() < 1e-12);
        assert!(orientation_residual(&ops, &id, K, Orient::Keeps) < 1e-12);
    }

    #[test]
    fn the_term_pulls_a_map_that_keeps_the_orientation_on_a_part_towards_the_mirror() {
        // The creature's mirror with its front half (z > 0) left in place: a reflection on
        // the back, the identity (which keeps the orientation) on the front. The fit to
        // that map with the term is nearer the mirror's own `C` than the plain fit.
        let c = creature(0.05);
        let spec = spectrum(&c.mesh);
        let ops = orientation_ops(&c.mesh, &spec, K);
        let n = spec.n_verts;
        let bad = c.half_mirror();
        let rows: Vec<u32> = (0..n as u32).collect();
        let images: Vec<u32> = rows.iter().map(|&v| bad[v as usize]).collect();
        let a = gather_rows(&spec.evecs, n, K, Some(&rows));
        let b = gather_rows(&spec.evecs, n, K, Some(&images));
        let w = vertex_areas(&c.mesh);
        let evals = &spec.evals[..K];
        let plain = fit_rows(&a, &b, &w, evals, K, 0.0);
        assert_eq!(
            fit_oriented(&a, &b, &w, evals, K, 0.0, &ops, 0.0, Orient::Reverses),
            plain
        );
        let oriented = fit_oriented(&a, &b, &w, evals, K, 0.0, &ops, 1.0, Orient::Reverses);
        let truth = pullback(&c.mesh, &spec, &c.mirror);
        let (r0, r1) = (
            orientation_residual(&ops, &plain, K, Orient::Reverses),
            orientation_residual(&ops, &oriented, K, Orient::Reverses),
        );
        assert!(r1 < 0.5 * r0, "residual {r0:.3} → {r1:.3}");
        let (d0, d1) = (dist(&plain, &truth), dist(&oriented, &truth));
        assert!(d1 < d0, "distance to the mirror's C: {d0:.3} → {d1:.3}");
    }
}
