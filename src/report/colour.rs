//! How the report colours a symmetry: a point and its image share a colour.
//!
//! For a map `T` (vertex `v` to `T(v)`, `None` outside a partial symmetry's region) the
//! colour of `v` comes from the midpoint `(p_v + p_T(v)) / 2` of the point and its image,
//! normalized in the mesh's bounding box and read as RGB. When `T` is an involution (a
//! reflection: `T(T(v)) = v`) the midpoint of `v` and of `T(v)` is the same point, so both
//! get the same colour exactly; the colour still varies along the shape, so a wrong map
//! shows as a colour that jumps. Vertices outside the region are grey, and the fixed set
//! (vertices whose image lies within `fixed_radius` of the bounding-box diagonal of them)
//! is drawn dark.

/// Colour of vertices outside a partial symmetry's region.
pub const OUTSIDE: [u8; 3] = [190, 190, 190];
/// Colour of the fixed set.
pub const FIXED: [u8; 3] = [25, 25, 25];

/// Per-vertex colours of the symmetry `map` over `positions` (see the module doc).
/// `fixed_radius` is a share of the bounding-box diagonal (0 draws no fixed set).
pub fn symmetry_colours(
    positions: &[[f64; 3]],
    map: &[Option<u32>],
    fixed_radius: f64,
) -> Vec<[u8; 3]> {
    let (lo, hi) = positions.iter().fold(
        ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]),
        |(lo, hi), p| {
            (
                [0, 1, 2].map(|i| lo[i].min(p[i])),
                [0, 1, 2].map(|i| hi[i].max(p[i])),
            )
        },
    );
    let ext = [0, 1, 2].map(|i| (hi[i] - lo[i]).max(f64::MIN_POSITIVE));
    let diag = ext.iter().map(|e| e * e).sum::<f64>().sqrt();
    positions
        .iter()
        .zip(map)
        .map(|(p, t)| {
            let Some(q) = t.and_then(|t| positions.get(t as usize)) else {
                return OUTSIDE;
            };
            let d2: f64 = (0..3).map(|i| (p[i] - q[i]).powi(2)).sum();
            if d2.sqrt() <= fixed_radius * diag {
                return FIXED;
            }
            // (p + q) / 2 is symmetric in p and q: v and T(v) get the same colour exactly.
            [0, 1, 2].map(|i| {
                let s = ((p[i] + q[i]) * 0.5 - lo[i]) / ext[i];
                (40.0 + 200.0 * s.clamp(0.0, 1.0)).round() as u8
            })
        })
        .collect()
}

/// A sequential colour for `x ∈ [0, 1]` (white to dark blue), for the |C| heatmap.
pub fn heat(x: f64) -> [u8; 3] {
    let t = if x.is_finite() {
        x.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let lerp = |a: f64, b: f64| (a + (b - a) * t).round() as u8;
    [lerp(255.0, 8.0), lerp(255.0, 48.0), lerp(255.0, 107.0)]
}

#[cfg(test)]
mod tests {
    use super::*;
    use symflow_stages::shapes::creature;

    #[test]
    fn a_point_and_its_mirror_image_share_a_colour_on_the_creature() {
        let c = creature(0.03);
        let map: Vec<Option<u32>> = c.mirror.iter().map(|&t| Some(t)).collect();
        let col = symmetry_colours(&c.mesh.positions, &map, 0.01);
        for (v, &t) in c.mirror.iter().enumerate() {
            assert_eq!(col[v], col[t as usize], "vertex {v} and its image {t}");
        }
        // The colours vary over the shape (a constant field would pass the check above).
        let mut distinct: Vec<[u8; 3]> = col.clone();
        distinct.sort_unstable();
        distinct.dedup();
        assert!(distinct.len() > 100, "{} distinct colours", distinct.len());
        // The mirror fixes the midline: some vertices are drawn as fixed, not most.
        let fixed = col.iter().filter(|&&x| x == FIXED).count();
        assert!(fixed > 0 && fixed < col.len() / 5, "{fixed} fixed");
    }

    #[test]
    fn unmapped_vertices_are_grey_and_the_identity_is_all_fixed() {
        let p = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        let col = symmetry_colours(&p, &[None, Some(1), Some(9)], 0.01);
        assert_eq!(col, vec![OUTSIDE, FIXED, OUTSIDE]);
        assert_eq!(heat(0.0), [255, 255, 255]);
        assert_eq!(heat(f64::NAN), [255, 255, 255]);
        assert_eq!(heat(2.0), [8, 48, 107]);
    }
}
