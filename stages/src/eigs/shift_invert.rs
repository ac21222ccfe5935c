//! The shift-inverted operator `B = M^{1/2} (L − σM)^{-1} M^{1/2}`, symmetric in the Euclidean
//! inner product, whose largest eigenvalues `θ = 1/(λ − σ)` are the smallest `λ` of
//! `L φ = λ M φ` (with `y = M^{1/2} φ`). `M` is diagonal, so the transformation is exact.
#![expect(non_snake_case)]

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::reborrow::ReborrowMut;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, LltRef, SymbolicCholesky,
    SymmetricOrdering,
};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side};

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
        Ok(Self {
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
        self.solve_columns(rhs, 0, self.stacks.len());
    }

    fn solve_columns(&self, rhs: MatMut<'_, f64>, first_stack: usize, n_stacks: usize) {
        if n_stacks > 1 && rhs.ncols() > 1 {
            let half = n_stacks / 2;
            let split = rhs.ncols() * half / n_stacks;
            let (left, right) = rhs.split_at_col_mut(split.max(1));
            rayon::join(
                || self.solve_columns(left, first_stack, half),
                || self.solve_columns(right, first_stack + half, n_stacks - half),
            );
            return;
        }
        let llt = LltRef::new(&self.symbolic, &self.values);
        let mut mem = self.stacks[first_stack]
            .lock()
            .unwrap_or_else(|e| e.into_inner());
        llt.solve_in_place_with_conj(Conj::No, rhs, Par::Seq, MemStack::new(&mut mem));
    }

    /// `Y ← B Y = M^{1/2} (L − σM)^{-1} M^{1/2} Y` in place, `y` of shape `(n_verts, c)`.
    pub fn apply(&self, mut y: MatMut<'_, f64>) {
        let scale = |y: &mut MatMut<'_, f64>| {
            for c in 0..y.ncols() {
                let col = y
                    .rb_mut()
                    .col_mut(c)
                    .try_as_col_major_mut()
                    .expect("contiguous column")
                    .as_slice_mut();
                for (v, s) in col.iter_mut().zip(&self.sqrt_mass) {
                    *v *= s;
                }
            }
        };
        scale(&mut y);
        self.solve_in_place(y.rb_mut());
        scale(&mut y);
    }
}
