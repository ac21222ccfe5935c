//! The off-diagonality of a functional map (paper §IV): `W` with `w_ij = 1 − exp(−d_ij²)`,
//! `d_ij = |i − j| / √2` the Euclidean distance of entry `(i, j)` from the main diagonal in
//! index units (no further scaling: one step off the diagonal weighs `1 − e^{−1/2} ≈ 0.39`,
//! three steps `≈ 0.99`), and the score `⟨W, |C|⟩ / Σ|c_ij|`: the fraction of the map's mass
//! off the diagonal, weighted, in `[0, 1)`. Dividing by the total mass makes scores of maps of
//! different sizes `k` comparable (an unnormalized `⟨W, |C|⟩` grows with `k`). `|C|` rather
//! than `C` because an eigenfunction's sign is arbitrary.

/// `W`, `(k, k)` column-major (symmetric).
pub fn offdiag_weights(k: usize) -> Vec<f64> {
    let mut w = vec![0.0; k * k];
    for j in 0..k {
        for i in 0..k {
            let d = (i as f64 - j as f64).abs() / std::f64::consts::SQRT_2;
            w[j * k + i] = 1.0 - (-d * d).exp();
        }
    }
    w
}

/// `⟨W, |C|⟩ / Σ|c_ij|` for `c` `(k, k)`; 0 for an all-zero map.
pub fn offdiag_score(c: &[f64], k: usize) -> f64 {
    let w = offdiag_weights(k);
    let total: f64 = c.iter().map(|x| x.abs()).sum();
    if total > 0.0 {
        c.iter().zip(&w).map(|(x, w)| x.abs() * w).sum::<f64>() / total
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn diagonal_maps_score_zero_at_any_size_and_far_entries_score_near_one() {
        for k in [5, 20, 60] {
            let mut c = vec![0.0; k * k];
            for i in 0..k {
                c[i * k + i] = if i % 2 == 0 { 1.0 } else { -1.0 };
            }
            assert_eq!(offdiag_score(&c, k), 0.0);
            // The anti-diagonal: every entry far from the diagonal except the middle one.
            let mut a = vec![0.0; k * k];
            for i in 0..k {
                a[(k - 1 - i) * k + i] = 1.0;
            }
            assert!(
                offdiag_score(&a, k) > 0.7,
                "k = {k}: {}",
                offdiag_score(&a, k)
            );
        }
        // One step off the diagonal weighs 1 − e^{−1/2}.
        let w = offdiag_weights(3);
        assert!((w[1] - (1.0 - (-0.5f64).exp())).abs() < 1e-15);
        assert_eq!(w[0], 0.0);
        assert_eq!(offdiag_score(&[0.0; 4], 2), 0.0);
    }
}
