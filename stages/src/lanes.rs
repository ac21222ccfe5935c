//! Lane-wise reductions over slices: squared distances and dot products.
//!
//! A plain `iter().map().sum()` over floats is one dependent chain of additions (the compiler
//! may not reassociate them), so a 100-dimensional distance costs ~100 add latencies. These
//! keep `LANES` independent partial sums, which the compiler maps onto SIMD registers, and add
//! them pairwise at the end: about 4–8× faster on the spectral embeddings' rows (dim 36–100),
//! which is where the nearest-neighbour descents, farthest-point sampling and distance
//! matrices spend their time.
//!
//! The summation order differs from the sequential one, so results differ from a naive sum by
//! rounding (relative `≈ dim · ε`); they are deterministic for a given input.

/// Independent partial sums: 16 `f32` or 8 `f64` (one AVX-512 register, two AVX ones).
const LANES_F64: usize = 8;
const LANES_F32: usize = 16;

macro_rules! lane_reduce {
    ($name:ident, $t:ty, $lanes:expr, |$x:ident, $y:ident| $term:expr, $doc:literal) => {
        #[doc = $doc]
        #[inline]
        pub fn $name(a: &[$t], b: &[$t]) -> $t {
            debug_assert_eq!(a.len(), b.len());
            let n = a.len().min(b.len());
            let (a, b) = (&a[..n], &b[..n]);
            let mut acc = [0.0 as $t; $lanes];
            let (ca, cb) = (a.chunks_exact($lanes), b.chunks_exact($lanes));
            let (ra, rb) = (ca.remainder(), cb.remainder());
            for (xa, xb) in ca.zip(cb) {
                for l in 0..$lanes {
                    let ($x, $y) = (xa[l], xb[l]);
                    acc[l] += $term;
                }
            }
            for (l, (&$x, &$y)) in ra.iter().zip(rb).enumerate() {
                acc[l] += $term;
            }
            // Pairwise: lanes l and l + w/2, halving the width.
            let mut w = $lanes;
            while w > 1 {
                w /= 2;
                for l in 0..w {
                    acc[l] += acc[l + w];
                }
            }
            acc[0]
        }
    };
}

lane_reduce!(
    sq_dist,
    f64,
    LANES_F64,
    |x, y| (x - y) * (x - y),
    "`‖a − b‖²` (`f64`)."
);
lane_reduce!(
    sq_dist_f32,
    f32,
    LANES_F32,
    |x, y| (x - y) * (x - y),
    "`‖a − b‖²` (`f32`)."
);
lane_reduce!(dot, f64, LANES_F64, |x, y| x * y, "`a · b` (`f64`).");

#[cfg(test)]
mod tests {
    use super::*;

    fn naive(a: &[f64], b: &[f64]) -> (f64, f64) {
        let d = a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum();
        let p = a.iter().zip(b).map(|(x, y)| x * y).sum();
        (d, p)
    }

    #[test]
    fn agree_with_sequential_sums_at_every_length() {
        // Lengths around the lane widths exercise the remainder and the pairwise tree.
        for n in [0, 1, 7, 8, 9, 15, 16, 17, 31, 99, 100, 257] {
            let a: Vec<f64> = (0..n).map(|i| ((i * 37 % 11) as f64 - 5.0) / 3.0).collect();
            let b: Vec<f64> = (0..n).map(|i| ((i * 13 % 7) as f64 - 3.0) / 7.0).collect();
            let (d, p) = naive(&a, &b);
            assert!((sq_dist(&a, &b) - d).abs() <= 1e-12 * (1.0 + d), "n = {n}");
            assert!(
                (dot(&a, &b) - p).abs() <= 1e-12 * (1.0 + p.abs()),
                "n = {n}"
            );
            let a32: Vec<f32> = a.iter().map(|&x| x as f32).collect();
            let b32: Vec<f32> = b.iter().map(|&x| x as f32).collect();
            let d32 = sq_dist_f32(&a32, &b32) as f64;
            assert!((d32 - d).abs() <= 1e-5 * (1.0 + d), "n = {n}: {d32} vs {d}");
        }
    }

    #[test]
    fn distance_to_itself_is_zero_and_symmetric() {
        let a: Vec<f64> = (0..100).map(|i| (i as f64).sin()).collect();
        let b: Vec<f64> = (0..100).map(|i| (i as f64).cos()).collect();
        assert_eq!(sq_dist(&a, &a), 0.0);
        assert_eq!(sq_dist(&a, &b), sq_dist(&b, &a));
    }
}
