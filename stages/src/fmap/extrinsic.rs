//! Extrinsic mirror seeds: the reflections of a shape through the three planes of its
//! principal axes (area-weighted, through the centroid), as pairs of samples. A shape whose
//! intrinsic metric is far from symmetric (SHREC'07 teddy 162: one arm bent down to its
//! leg) can still be close to a mirror in space; such a pairing seeds a global map that the
//! intrinsic voting did not find.

use faer::{Mat, Side};

use crate::mesh::Mesh;

/// One plane's pairing of samples.
pub struct MirrorSeed {
    /// Unit normal of the plane (through the centroid).
    pub normal: [f64; 3],
    /// Mean distance from a reflected sample to its nearest vertex, over √area.
    pub residual: f64,
    /// `(sample, nearest vertex to its reflection)`.
    pub pairs: Vec<[u32; 2]>,
}

/// The three principal planes' seeds, most self-coincident (lowest residual) first.
/// `mass` `(n_verts,)` weighs the centroid and the covariance.
pub fn mirror_seeds(mesh: &Mesh, mass: &[f64], samples: &[u32]) -> Vec<MirrorSeed> {
    let p = &mesh.positions;
    let total: f64 = mass.iter().sum::<f64>().max(f64::MIN_POSITIVE);
    let mut c = [0.0; 3];
    for (x, &w) in p.iter().zip(mass) {
        (0..3).for_each(|i| c[i] += w * x[i] / total);
    }
    let cov = Mat::<f64>::from_fn(3, 3, |i, j| {
        p.iter()
            .zip(mass)
            .map(|(x, &w)| w * (x[i] - c[i]) * (x[j] - c[j]))
            .sum::<f64>()
            / total
    });
    let Ok(evd) = cov.self_adjoint_eigen(Side::Lower) else {
        return Vec::new();
    };
    let area: f64 = (0..mesh.n_faces()).map(|f| mesh.face_area(f)).sum();
    let scale = area.sqrt().max(f64::MIN_POSITIVE);
    let mut out: Vec<MirrorSeed> = (0..3)
        .map(|a| {
            let u = evd.U();
            let n = [u[(0, a)], u[(1, a)], u[(2, a)]];
            let mut residual = 0.0;
            let pairs = samples
                .iter()
                .map(|&s| {
                    let x = p[s as usize];
                    let h: f64 = (0..3).map(|i| (x[i] - c[i]) * n[i]).sum();
                    let r = [
                        x[0] - 2.0 * h * n[0],
                        x[1] - 2.0 * h * n[1],
                        x[2] - 2.0 * h * n[2],
                    ];
                    let (d2, v) = p
                        .iter()
                        .enumerate()
                        .map(|(v, q)| {
                            (
                                (q[0] - r[0]).powi(2)
                                    + (q[1] - r[1]).powi(2)
                                    + (q[2] - r[2]).powi(2),
                                v,
                            )
                        })
                        .fold((f64::INFINITY, 0), |a, b| if b.0 < a.0 { b } else { a });
                    residual += d2.sqrt();
                    [s, v as u32]
                })
                .collect();
            MirrorSeed {
                normal: n,
                residual: residual / samples.len().max(1) as f64 / scale,
                pairs,
            }
        })
        .collect();
    out.sort_by(|a, b| a.residual.total_cmp(&b.residual));
    out
}

#[cfg(test)]
mod tests {
    use super::mirror_seeds;
    use crate::fmap::vertex_areas;
    use crate::shapes::creature;

    /// The creature is built mirror-symmetric in x bit for bit: its most self-coincident
    /// principal plane is x = 0, and that plane pairs every sample with its known mirror.
    #[test]
    fn the_creatures_first_seed_is_its_known_mirror() {
        let c = creature(0.05);
        let samples: Vec<u32> = (0..c.mesh.n_verts() as u32).step_by(7).collect();
        let seeds = mirror_seeds(&c.mesh, &vertex_areas(&c.mesh), &samples);
        assert_eq!(seeds.len(), 3);
        let s = &seeds[0];
        assert!(s.normal[0].abs() > 1.0 - 1e-9, "normal {:?}", s.normal);
        assert!(s.residual < 1e-9, "residual {}", s.residual);
        for p in &s.pairs {
            assert_eq!(p[1], c.mirror[p[0] as usize], "sample {}", p[0]);
        }
        // The other two planes are no mirrors of it (head and tail, back and legs).
        assert!(
            seeds[1..].iter().all(|t| t.residual > 0.01),
            "residuals {:?}",
            seeds.iter().map(|t| t.residual).collect::<Vec<_>>()
        );
        assert!(seeds.windows(2).all(|w| w[0].residual <= w[1].residual));
    }
}
