//! Parametric built-in meshes: icosphere, torus, capsule, flat square patch.

use std::collections::HashMap;

use crate::mesh::Mesh;

/// Unit icosphere: an icosahedron subdivided `level` times (each level splits every triangle
/// into four), vertices projected onto the unit sphere. `10·4^level + 2` vertices
/// (level 5: 10 242).
pub fn icosphere(level: u32) -> Mesh {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let mut positions: Vec<[f64; 3]> = [
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ]
    .iter()
    .map(|&p| normalize(p))
    .collect();
    let mut faces: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..level {
        let mut mid: HashMap<(u32, u32), u32> = HashMap::new();
        let mut midpoint = |a: u32, b: u32, positions: &mut Vec<[f64; 3]>| -> u32 {
            *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
                let (p, q) = (positions[a as usize], positions[b as usize]);
                positions.push(normalize([p[0] + q[0], p[1] + q[1], p[2] + q[2]]));
                positions.len() as u32 - 1
            })
        };
        let mut next = Vec::with_capacity(faces.len() * 4);
        for &[a, b, c] in &faces {
            let ab = midpoint(a, b, &mut positions);
            let bc = midpoint(b, c, &mut positions);
            let ca = midpoint(c, a, &mut positions);
            next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        faces = next;
    }
    Mesh::new(positions, faces)
}

/// Torus around the z axis with tube centre radius `major` and tube radius `minor`,
/// `n_major × n_minor` vertices.
pub fn torus(major: f64, minor: f64, n_major: u32, n_minor: u32) -> Mesh {
    let mut positions = Vec::with_capacity((n_major * n_minor) as usize);
    for i in 0..n_major {
        let u = 2.0 * std::f64::consts::PI * i as f64 / n_major as f64;
        for j in 0..n_minor {
            let v = 2.0 * std::f64::consts::PI * j as f64 / n_minor as f64;
            let r = major + minor * v.cos();
            positions.push([r * u.cos(), r * u.sin(), minor * v.sin()]);
        }
    }
    let id = |i: u32, j: u32| (i % n_major) * n_minor + (j % n_minor);
    let mut faces = Vec::new();
    for i in 0..n_major {
        for j in 0..n_minor {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            faces.extend([[a, b, c], [a, c, d]]);
        }
    }
    Mesh::new(positions, faces)
}

/// Capsule along z: a cylinder of `radius` and length `2·half_length` closed by hemispheres;
/// `n_around` vertices per ring, `n_cap` rings per hemisphere, `n_body` cylinder segments.
pub fn capsule(radius: f64, half_length: f64, n_around: u32, n_cap: u32, n_body: u32) -> Mesh {
    use std::f64::consts::FRAC_PI_2;
    // Rings from the south pole up: (z, ring radius).
    let mut rings = Vec::new();
    for i in 1..=n_cap {
        let a = -FRAC_PI_2 + FRAC_PI_2 * i as f64 / n_cap as f64;
        rings.push((-half_length + radius * a.sin(), radius * a.cos()));
    }
    for i in 1..n_body {
        rings.push((
            -half_length + 2.0 * half_length * i as f64 / n_body as f64,
            radius,
        ));
    }
    for i in 0..n_cap {
        let a = FRAC_PI_2 * i as f64 / n_cap as f64;
        rings.push((half_length + radius * a.sin(), radius * a.cos()));
    }
    let mut positions = vec![[0.0, 0.0, -half_length - radius]];
    for &(z, r) in &rings {
        for j in 0..n_around {
            let t = 2.0 * std::f64::consts::PI * j as f64 / n_around as f64;
            positions.push([r * t.cos(), r * t.sin(), z]);
        }
    }
    positions.push([0.0, 0.0, half_length + radius]);
    let north = positions.len() as u32 - 1;
    let ring = |r: u32, j: u32| 1 + r * n_around + j % n_around;
    let mut faces = Vec::new();
    for j in 0..n_around {
        faces.push([0, ring(0, j + 1), ring(0, j)]);
    }
    for r in 0..rings.len() as u32 - 1 {
        for j in 0..n_around {
            let (a, b, c, d) = (
                ring(r, j),
                ring(r, j + 1),
                ring(r + 1, j + 1),
                ring(r + 1, j),
            );
            faces.extend([[a, b, c], [a, c, d]]);
        }
    }
    let last = rings.len() as u32 - 1;
    for j in 0..n_around {
        faces.push([north, ring(last, j), ring(last, j + 1)]);
    }
    Mesh::new(positions, faces)
}

/// The flat unit square `[0, 1]²` (z = 0) as an `n × n` grid of squares, each split in two
/// along alternating diagonals; `(n+1)²` vertices, a free boundary.
pub fn square_patch(n: u32) -> Mesh {
    let mut positions = Vec::with_capacity(((n + 1) * (n + 1)) as usize);
    for j in 0..=n {
        for i in 0..=n {
            positions.push([i as f64 / n as f64, j as f64 / n as f64, 0.0]);
        }
    }
    let id = |i: u32, j: u32| j * (n + 1) + i;
    let mut faces = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            if (i + j) % 2 == 0 {
                faces.extend([[a, b, c], [a, c, d]]);
            } else {
                faces.extend([[a, b, d], [b, c, d]]);
            }
        }
    }
    Mesh::new(positions, faces)
}

fn normalize(p: [f64; 3]) -> [f64; 3] {
    let n = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
    [p[0] / n, p[1] / n, p[2] / n]
}
