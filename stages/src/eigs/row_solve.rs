//! Triangular solves with a simplicial sparse Cholesky factor `P A Pᵀ = L Lᵀ` for a few
//! right-hand sides at once, stored **row-major** (`(n, w)`, a row's `w` values contiguous).
//!
//! faer's simplicial solve keeps the right-hand sides column-major, so each update
//! `x[i] −= l_ij x[j]` of a factor entry touches `w` cache lines scattered over `w` columns.
//! Row-major, it touches one: the solve is bound by those scattered accesses (the factor
//! itself streams), so the eigensolver's block solves run about twice as fast. The
//! arithmetic per entry is the same as faer's (`x_j · (1/l_jj)`, then the updates in the
//! factor's order), only the order of independent columns differs.

use faer::sparse::linalg::cholesky::{SymbolicCholesky, SymbolicCholeskyRaw};

/// The lower factor `L` of a simplicial `LLᵀ` (CSC, diagonal first in each column, borrowed
/// from a faer factorization) with the fill-reducing permutation.
pub(crate) struct SimplicialFactor<'a> {
    col_ptr: &'a [usize],
    row_idx: &'a [usize],
    values: &'a [f64],
    /// `1 / l_jj` and the permutation, computed once per factorization.
    prep: &'a RowSolvePrep,
}

/// What a [`SimplicialFactor`] needs besides faer's arrays, kept beside the factorization.
pub(crate) struct RowSolvePrep {
    /// `1 / l_jj`, `(n,)`.
    inv_diag: Vec<f64>,
    /// `fwd[i]`: the original row that is row `i` of the permuted system, `(n,)`.
    fwd: Vec<usize>,
}

impl RowSolvePrep {
    /// For the factor `symbolic` + `values`, or `None` when faer chose a supernodal one (then
    /// its own solve, dense within supernodes, is used).
    pub(crate) fn new(symbolic: &SymbolicCholesky<usize>, values: &[f64]) -> Option<Self> {
        let SymbolicCholeskyRaw::Simplicial(s) = symbolic.raw() else {
            return None;
        };
        let n = symbolic.nrows();
        let (col_ptr, row_idx) = (s.col_ptr(), s.row_idx());
        let inv_diag = (0..n)
            .map(|j| {
                debug_assert_eq!(row_idx[col_ptr[j]], j, "diagonal first");
                values[col_ptr[j]].recip()
            })
            .collect();
        let fwd = match symbolic.perm() {
            Some(p) => p.arrays().0.to_vec(),
            None => (0..n).collect(),
        };
        Some(Self { inv_diag, fwd })
    }
}

impl<'a> SimplicialFactor<'a> {
    /// The factor of `symbolic` + `values` with its `prep`; `None` for a supernodal one.
    pub(crate) fn new(
        symbolic: &'a SymbolicCholesky<usize>,
        values: &'a [f64],
        prep: &'a RowSolvePrep,
    ) -> Option<Self> {
        let SymbolicCholeskyRaw::Simplicial(s) = symbolic.raw() else {
            return None;
        };
        Some(Self {
            col_ptr: s.col_ptr(),
            row_idx: s.row_idx(),
            values,
            prep,
        })
    }

    /// Rows of the system.
    pub(crate) fn n(&self) -> usize {
        self.prep.inv_diag.len()
    }

    /// The permutation: row `i` of the permuted system is original row `fwd()[i]`.
    pub(crate) fn fwd(&self) -> &[usize] {
        &self.prep.fwd
    }

    /// Solves `L Lᵀ y = x` in place for the **permuted** right-hand sides `x`, `(n, w)`
    /// row-major (`x.len() = n · w`).
    pub(crate) fn solve_permuted(&self, x: &mut [f64], w: usize) {
        match w {
            1 => self.solve_w::<1>(x),
            2 => self.solve_w::<2>(x),
            3 => self.solve_w::<3>(x),
            4 => self.solve_w::<4>(x),
            8 => self.solve_w::<8>(x),
            _ => {
                // Other widths: groups of 4, then the rest one at a time, through a copy.
                let n = self.n();
                let mut c0 = 0;
                while c0 < w {
                    let g = if w - c0 >= 4 { 4 } else { 1 };
                    let mut part: Vec<f64> = (0..n)
                        .flat_map(|r| x[r * w + c0..r * w + c0 + g].iter().copied())
                        .collect();
                    self.solve_permuted(&mut part, g);
                    for r in 0..n {
                        x[r * w + c0..r * w + c0 + g].copy_from_slice(&part[r * g..(r + 1) * g]);
                    }
                    c0 += g;
                }
            }
        }
    }

    fn solve_w<const W: usize>(&self, x: &mut [f64]) {
        let n = self.n();
        assert_eq!(x.len(), n * W, "right-hand sides are (n, w) row-major");
        let row = |x: &[f64], i: usize| -> [f64; W] {
            x[i * W..(i + 1) * W].try_into().expect("W values")
        };
        // L y = x, column by column: y_j = x_j / l_jj, then x_i −= l_ij y_j below.
        for j in 0..n {
            let (s, e) = (self.col_ptr[j], self.col_ptr[j + 1]);
            let d = self.prep.inv_diag[j];
            let mut xj = row(x, j);
            xj.iter_mut().for_each(|v| *v *= d);
            x[j * W..(j + 1) * W].copy_from_slice(&xj);
            for p in s + 1..e {
                let (i, l) = (self.row_idx[p], self.values[p]);
                let xi = &mut x[i * W..(i + 1) * W];
                for c in 0..W {
                    xi[c] -= l * xj[c];
                }
            }
        }
        // Lᵀ z = y, backwards: z_j = (y_j − Σ_{i > j} l_ij z_i) / l_jj.
        for j in (0..n).rev() {
            let (s, e) = (self.col_ptr[j], self.col_ptr[j + 1]);
            let mut acc = row(x, j);
            for p in s + 1..e {
                let (i, l) = (self.row_idx[p], self.values[p]);
                let xi = row(x, i);
                for c in 0..W {
                    acc[c] -= l * xi[c];
                }
            }
            let d = self.prep.inv_diag[j];
            acc.iter_mut().for_each(|v| *v *= d);
            x[j * W..(j + 1) * W].copy_from_slice(&acc);
        }
    }
}
