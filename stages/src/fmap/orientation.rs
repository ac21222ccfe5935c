//! Whether a map between samples of a surface keeps or reverses its orientation. A reflection
//! reverses the orientation of the surface everywhere; a rotation (say, a half turn of a
//! human about the vertical axis, left ↔ right *and* front ↔ back) keeps it. Both can be
//! near-isometries of a shape whose front and back are alike, and both are involutions, so
//! the distance criteria alone cannot tell them apart; the orientation can.
//!
//! Around sample `x`, with two nearby samples `y`, `z` spanning a proper triangle, the
//! orientation is `sign(n_x · ((y − x) × (z − x)))` (`n_x` the area-weighted vertex normal);
//! the map reverses it at `x` when the same sign at `T x`, `T y`, `T z` differs.

use crate::mesh::Mesh;

/// Triangles of samples for [`reversed_fraction`]: for each sample (an index into `samples`)
/// its two nearest samples that span a triangle whose smallest angle is not tiny, or `None`.
/// Euclidean, `O(m²)` in the number of samples.
pub fn sample_triangles(mesh: &Mesh, samples: &[u32]) -> Vec<Option<[u32; 2]>> {
    use rayon::prelude::*;
    const NEAR: usize = 8;
    let pts: Vec<[f64; 3]> = samples
        .iter()
        .map(|&v| mesh.positions[v as usize])
        .collect();
    (0..pts.len())
        .into_par_iter()
        .map(|i| {
            let x = pts[i];
            // The NEAR nearest other samples, nearest first (insertion into a short list).
            let mut near = [(f64::INFINITY, usize::MAX); NEAR];
            for (j, &q) in pts.iter().enumerate() {
                let d = dist2(x, q);
                if j == i || d >= near[NEAR - 1].0 {
                    continue;
                }
                let mut k = NEAR - 1;
                while k > 0 && near[k - 1].0 > d {
                    near[k] = near[k - 1];
                    k -= 1;
                }
                near[k] = (d, j);
            }
            let found = near.iter().take_while(|e| e.1 != usize::MAX).count();
            if found < 2 {
                return None;
            }
            let y = near[0].1;
            let u = sub(pts[y], x);
            near[1..found]
                .iter()
                .find(|&&(_, z)| {
                    let v = sub(pts[z], x);
                    // sin of the angle at x above 0.5 (30° … 150°).
                    norm2(cross(u, v)) > 0.25 * norm2(u) * norm2(v)
                })
                .map(|&(_, z)| [y as u32, z as u32])
        })
        .collect()
}

/// Fraction of the sample triangles `tri` (from [`sample_triangles`]) whose orientation the
/// sample map `t_s` (`(m,)`, indices into `samples`) reverses, among those whose three images
/// are distinct; 0.5 when there are none. About 1 for a reflection, about 0 for a rotation.
pub fn reversed_fraction(
    mesh: &Mesh,
    normals: &[[f64; 3]],
    samples: &[u32],
    tri: &[Option<[u32; 2]>],
    t_s: &[u32],
) -> f64 {
    let images: Vec<u32> = t_s.iter().map(|&t| samples[t as usize]).collect();
    reversed_fraction_of_images(mesh, normals, samples, tri, &images)
}

/// [`reversed_fraction`] of a map given by the *vertex* `images[i]` of each sample
/// `samples[i]` (a dense map read on the samples), `(m,)` both.
fn reversed_fraction_of_images(
    mesh: &Mesh,
    normals: &[[f64; 3]],
    samples: &[u32],
    tri: &[Option<[u32; 2]>],
    images: &[u32],
) -> f64 {
    let sign = |a: u32, b: u32, c: u32| {
        let x = mesh.positions[a as usize];
        let e = cross(
            sub(mesh.positions[b as usize], x),
            sub(mesh.positions[c as usize], x),
        );
        dot(normals[a as usize], e).signum()
    };
    let (mut reversed, mut counted) = (0usize, 0usize);
    for (i, t) in tri.iter().enumerate() {
        let Some([y, z]) = *t else { continue };
        let (y, z) = (y as usize, z as usize);
        let (ti, ty, tz) = (images[i], images[y], images[z]);
        if ti == ty || ty == tz || ti == tz {
            continue;
        }
        counted += 1;
        if sign(samples[i], samples[y], samples[z]) * sign(ti, ty, tz) < 0.0 {
            reversed += 1;
        }
    }
    if counted == 0 {
        0.5
    } else {
        reversed as f64 / counted as f64
    }
}

/// Area fraction of the faces (among those whose three images are distinct and defined)
/// whose orientation the dense `map` (`(n_verts,)`, −1 undefined) reverses; 0.5 when there
/// are none. The face-level reading of [`reversed_fraction`]: it needs no sample triangles,
/// which on thin parts (an octopus' arms) can span two parts.
pub fn reversed_area_fraction(mesh: &Mesh, normals: &[[f64; 3]], map: &[i32]) -> f64 {
    let sign = |a: usize, b: usize, c: usize| {
        let x = mesh.positions[a];
        let e = cross(sub(mesh.positions[b], x), sub(mesh.positions[c], x));
        dot(normals[a], e).signum()
    };
    let (mut reversed, mut counted) = (0.0, 0.0);
    for (f, &[a, b, c]) in mesh.faces.iter().enumerate() {
        let (ta, tb, tc) = (map[a as usize], map[b as usize], map[c as usize]);
        if ta < 0 || tb < 0 || tc < 0 || ta == tb || tb == tc || ta == tc {
            continue;
        }
        let area = mesh.face_area(f);
        counted += area;
        let here = sign(a as usize, b as usize, c as usize);
        if here * sign(ta as usize, tb as usize, tc as usize) < 0.0 {
            reversed += area;
        }
    }
    if counted > 0.0 {
        reversed / counted
    } else {
        0.5
    }
}

/// Area-weighted vertex normals (not normalized), `(n_verts,)`.
pub fn vertex_normals(mesh: &Mesh) -> Vec<[f64; 3]> {
    let mut n = vec![[0.0; 3]; mesh.n_verts()];
    for f in &mesh.faces {
        let [a, b, c] = f.map(|v| mesh.positions[v as usize]);
        let fnrm = cross(sub(b, a), sub(c, a));
        for &v in f {
            for k in 0..3 {
                n[v as usize][k] += fnrm[k];
            }
        }
    }
    n
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn norm2(a: [f64; 3]) -> f64 {
    dot(a, a)
}

fn dist2(a: [f64; 3], b: [f64; 3]) -> f64 {
    norm2(sub(a, b))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes::icosphere;

    /// The sample map of `f` on the vertices of a sphere: each vertex to the vertex nearest
    /// to `f(position)`.
    fn vertex_map(mesh: &Mesh, f: impl Fn([f64; 3]) -> [f64; 3]) -> Vec<u32> {
        mesh.positions
            .iter()
            .map(|&p| {
                let q = f(p);
                (0..mesh.n_verts())
                    .min_by(|&a, &b| {
                        dist2(mesh.positions[a], q).total_cmp(&dist2(mesh.positions[b], q))
                    })
                    .unwrap() as u32
            })
            .collect()
    }

    #[test]
    fn reflections_reverse_the_orientation_and_rotations_keep_it() {
        let mesh = icosphere(2);
        let samples: Vec<u32> = (0..mesh.n_verts() as u32).collect();
        let normals = vertex_normals(&mesh);
        let tri = sample_triangles(&mesh, &samples);
        assert!(tri.iter().filter(|t| t.is_some()).count() * 10 >= 9 * samples.len());
        let frac = |f: &dyn Fn([f64; 3]) -> [f64; 3]| {
            reversed_fraction(&mesh, &normals, &samples, &tri, &vertex_map(&mesh, f))
        };
        let mirror = frac(&|p| [-p[0], p[1], p[2]]);
        let half_turn = frac(&|p| [-p[0], p[1], -p[2]]);
        let point_reflection = frac(&|p| [-p[0], -p[1], -p[2]]);
        assert!(mirror > 0.95, "a mirror reverses: {mirror}");
        assert!(half_turn < 0.05, "a half turn keeps: {half_turn}");
        assert!(
            point_reflection > 0.95,
            "x ↦ −x reverses: {point_reflection}"
        );
        // The identity sends a triangle onto itself: kept.
        assert_eq!(frac(&|p| p), 0.0);
    }
}
