//! The shift-inverted operator `B = M^{1/2} (L − σM)^{-1} M^{1/2}`, symmetric in the Euclidean
//! inner product, whose largest eigenvalues `θ = 1/(λ − σ)` are the smallest `λ` of
//! `L φ = λ M φ` (with `y = M^{1/2} φ`). `M` is diagonal, so the transformation is exact.
#![expect(non_snake_case)]

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::reborrow::{Reborrow, ReborrowMut};
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, LltRef, SymbolicCholesky,
    SymmetricOrdering,
};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side};

use super::row_solve::{RowSolvePrep, SimplicialFactor};
use super::EigsError;
use crate::laplacian::Operators;

/// A factorized `L − σM` with the diagonal scaling of `M`, applying `B` to blocks of vectors.
///
/// Analysis (AMD ordering, symbolic factorization) and the numeric factorization are kept, so
/// the factor can serve many solves (and other users of the same matrix, e.g. the heat method).
pub struct ShiftInvert {
    symbolic: SymbolicCholesky<usize>,
    values: Vec<f64>,
    sqrt_mass: Vec<f64>,
    /// The absolute shift σ.
    pub sigma: f64,
    /// One solve workspace per thread of `par`; solves of column groups run in parallel.
    stacks: Vec<std::sync::Mutex<MemBuffer>>,
    /// The row-major solve's data when the factor is simplicial (see `row_solve.rs`).
    rows: Option<RowSolvePrep>,
    block: usize,
}

impl ShiftInvert {
    /// Factorizes `L − σM` (lower triangle, AMD ordering). `par` drives the numeric
    /// factorization; solves are sequential. `block` is the widest right-hand side to be solved.
    ///
    /// # Errors
    /// [`EigsError::Factorization`] if the matrix is not numerically positive definite.
    pub fn new(ops: &Operators, sigma: f64, block: usize, par: Par) -> Result<Self, EigsError> {
        let n = ops.n_verts();
        let L = &ops.stiffness;
        // Lower triangle of L − σM in CSC (sprs CSC columns have sorted row indices).
        let mut col_ptr = Vec::with_capacity(n + 1);
        let mut row_idx = Vec::with_capacity(L.nnz() / 2 + n);
        let mut values = Vec::with_capacity(L.nnz() / 2 + n);
        col_ptr.push(0usize);
        for (j, col) in L.outer_iterator().enumerate() {
            let mut has_diag = false;
            for (i, &v) in col.iter() {
                if i == j {
                    has_diag = true;
                    row_idx.push(i);
                    values.push(v - sigma * ops.mass[j]);
                } else if i > j {
                    if !has_diag {
                        row_idx.push(j);
                        values.push(-sigma * ops.mass[j]);
                        has_diag = true;
                    }
                    row_idx.push(i);
                    values.push(v);
                }
            }
            if !has_diag {
                row_idx.push(j);
                values.push(-sigma * ops.mass[j]);
            }
            col_ptr.push(row_idx.len());
        }
        let fail = |reason: String| EigsError::Factorization { sigma, reason };
        let sym = SymbolicSparseColMatRef::new_checked(n, n, &col_ptr, None, &row_idx);
        let A = SparseColMatRef::new(sym, &values);
        let symbolic = factorize_symbolic_cholesky(
            sym,
            Side::Lower,
            SymmetricOrdering::Amd,
            CholeskySymbolicParams::default(),
        )
        .map_err(|e| fail(format!("{e:?}")))?;
        let scratch = symbolic
            .factorize_numeric_llt_scratch::<f64>(par, Default::default())
            .or(symbolic.solve_in_place_scratch::<f64>(block, Par::Seq));
        let alloc = |req| {
            MemBuffer::try_new(req).map_err(|e| fail(format!("workspace allocation failed: {e:?}")))
        };
        let mut mem = alloc(scratch)?;
        let mut lvalues = vec![0.0; symbolic.len_val()];
        symbolic
            .factorize_numeric_llt(
                &mut lvalues,
                A,
                Side::Lower,
                LltRegularization::default(),
                par,
                MemStack::new(&mut mem),
                Default::default(),
            )
            .map_err(|e| fail(format!("{e}")))?;
        let sqrt_mass = ops.mass.iter().map(|m| m.sqrt()).collect();
        let threads = match par {
            Par::Seq => 1,
            Par::Rayon(t) => t.get().min(block.max(1)),
        };
        let mut stacks = vec![std::sync::Mutex::new(mem)];
        for _ in 1..threads {
            stacks.push(std::sync::Mutex::new(alloc(
                symbolic.solve_in_place_scratch::<f64>(block, Par::Seq),
            )?));
        }
        let rows = RowSolvePrep::new(&symbolic, &lvalues);
        Ok(Self {
            rows,
            symbolic,
            values: lvalues,
            sqrt_mass,
            sigma,
            stacks,
            block,
        })
    }

    /// Non-zeros of the Cholesky factor.
    pub fn factor_nnz(&self) -> usize {
        self.values.len()
    }

    /// Solves `(L − σM) X = RHS` in place; `rhs` is `(n_verts, c)` with `c ≤ block`. Each
    /// triangular solve is sequential; column groups are solved on parallel threads when the
    /// factorization was built with `Par::Rayon`.
    pub fn solve_in_place(&self, rhs: MatMut<'_, f64>) {
        assert!(rhs.ncols() <= self.block, "solve wider than the workspace");
        self.solve_columns(rhs, 0, self.stacks.len(), None);
    }

    /// The columns of `rhs` split over `n_stacks` threads; each group is solved with
    /// `D (L − σM)^{-1} D` where `D = diag(scale)` (identity when `None`).
    fn solve_columns(
        &self,
        rhs: MatMut<'_, f64>,
        first_stack: usize,
        n_stacks: usize,
        scale: Option<&[f64]>,
    ) {
        if n_stacks > 1 && rhs.ncols() > 1 {
            let half = n_stacks / 2;
            let split = rhs.ncols() * half / n_stacks;
            let (left, right) = rhs.split_at_col_mut(split.max(1));
            rayon::join(
                || self.solve_columns(left, first_stack, half, scale),
                || self.solve_columns(right, first_stack + half, n_stacks - half, scale),
            );
            return;
        }
        let simplicial = self
            .rows
            .as_ref()
            .and_then(|p| SimplicialFactor::new(&self.symbolic, &self.values, p));
        match simplicial {
            Some(f) => solve_rows(&f, rhs, scale),
            None => {
                let mut rhs = rhs;
                if let Some(s) = scale {
                    scale_rows(rhs.rb_mut(), s);
                }
                let llt = LltRef::new(&self.symbolic, &self.values);
                let mut mem = self.stacks[first_stack]
                    .lock()
                    .unwrap_or_else(|e| e.into_inner());
                llt.solve_in_place_with_conj(
                    Conj::No,
                    rhs.rb_mut(),
                    Par::Seq,
                    MemStack::new(&mut mem),
                );
                if let Some(s) = scale {
                    scale_rows(rhs, s);
                }
            }
        }
    }

    /// `Y ← B Y = M^{1/2} (L − σM)^{-1} M^{1/2} Y` in place, `y` of shape `(n_verts, c)`.
    pub fn apply(&self, y: MatMut<'_, f64>) {
        self.solve_columns(y, 0, self.stacks.len(), Some(&self.sqrt_mass));
    }
}

/// `y[r, c] *= s[r]` for every column.
fn scale_rows(mut y: MatMut<'_, f64>, s: &[f64]) {
    for c in 0..y.ncols() {
        let col = y
            .rb_mut()
            .col_mut(c)
            .try_as_col_major_mut()
            .expect("contiguous column")
            .as_slice_mut();
        for (v, si) in col.iter_mut().zip(s) {
            *v *= si;
        }
    }
}

/// `rhs ← D A⁻¹ D rhs` through the row-major solve: the columns are gathered, permuted and
/// scaled into one `(n, c)` row-major buffer, solved, and scattered back.
fn solve_rows(f: &SimplicialFactor<'_>, mut rhs: MatMut<'_, f64>, scale: Option<&[f64]>) {
    let (n, w) = (f.n(), rhs.ncols());
    let fwd = f.fwd();
    let mut x = vec![0.0; n * w];
    for c in 0..w {
        let col = rhs
            .rb()
            .col(c)
            .try_as_col_major()
            .expect("contiguous column")
            .as_slice();
        for (i, &r) in fwd.iter().enumerate() {
            x[i * w + c] = col[r] * scale.map_or(1.0, |s| s[r]);
        }
    }
    f.solve_permuted(&mut x, w);
    for c in 0..w {
        let col = rhs
            .rb_mut()
            .col_mut(c)
            .try_as_col_major_mut()
            .expect("contiguous column")
            .as_slice_mut();
        for (i, &r) in fwd.iter().enumerate() {
            col[r] = x[i * w + c] * scale.map_or(1.0, |s| s[r]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eigs::stiffness_mul;
    use crate::laplacian::{cotan_laplacian, LaplacianOptions};
    use crate::shapes::torus;

    /// `(L − σM) X = B` for every width the row-major solve specializes (1–4, 8) and the
    /// others (5–7, 9 through groups), on one and two threads: the residual is at rounding.
    #[test]
    fn solves_every_width_to_rounding() {
        let ops = cotan_laplacian(&torus(1.0, 0.4, 40, 20), &LaplacianOptions::default()).unwrap();
        let n = ops.n_verts();
        let sigma = -0.5;
        for par in [Par::Seq, Par::rayon(2)] {
            let si = ShiftInvert::new(&ops, sigma, 9, par).unwrap();
            assert!(si.rows.is_some(), "a torus this size factors simplicially");
            for w in 1..=9 {
                let b =
                    faer::Mat::<f64>::from_fn(n, w, |i, j| ((i * 31 + j * 17) % 23) as f64 - 11.0);
                let mut x = b.clone();
                si.solve_in_place(x.as_mut());
                for j in 0..w {
                    let xj: Vec<f64> = (0..n).map(|i| x[(i, j)]).collect();
                    let lx = stiffness_mul(&ops.stiffness, &xj);
                    let res = (0..n)
                        .map(|i| (lx[i] - sigma * ops.mass[i] * xj[i] - b[(i, j)]).powi(2))
                        .sum::<f64>()
                        .sqrt();
                    let norm = (0..n).map(|i| b[(i, j)].powi(2)).sum::<f64>().sqrt();
                    assert!(
                        res <= 1e-9 * norm,
                        "width {w}, column {j}: residual {res:e}"
                    );
                }
            }
        }
    }
}
