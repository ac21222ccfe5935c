//! A small z-buffered triangle rasterizer with Lambert shading, for the report's renders.
//!
//! The camera is orthographic: a view is a unit direction `d` the camera looks along and an
//! up vector; the mesh's bounding sphere is fitted into the image with a margin. Pixel
//! centres are sampled (top-left rule not needed: a pixel belongs to every triangle whose
//! closed area contains its centre; the depth test picks the nearest). Colours are per
//! vertex, interpolated barycentrically, then multiplied by `ambient + (1 − ambient)·|n·d|`
//! with the face normal `n` (two-sided: open surfaces show their back faces lit).

/// A view direction and the image's up vector (both need not be unit; not parallel).
#[derive(Clone, Copy, Debug)]
pub struct View {
    /// The direction the camera looks along (from the eye into the scene).
    pub dir: [f64; 3],
    /// What is up in the image.
    pub up: [f64; 3],
}

impl View {
    /// Looking along −z (the front), y up.
    pub const FRONT: View = View {
        dir: [0.0, 0.0, -1.0],
        up: [0.0, 1.0, 0.0],
    };
    /// From the side and slightly above: a three-quarter view.
    pub const THREE_QUARTER: View = View {
        dir: [-0.6, -0.35, -0.72],
        up: [0.0, 1.0, 0.0],
    };
    /// Looking down −y (from above), −z up.
    pub const TOP: View = View {
        dir: [0.0, -1.0, 0.0],
        up: [0.0, 0.0, -1.0],
    };
}

/// The principal axes of `positions` (unit vectors, by descending extent), from the
/// eigenvectors of their covariance; `None` for fewer than two distinct finite points.
pub fn principal_axes(positions: &[[f64; 3]]) -> Option<[[f64; 3]; 3]> {
    let pts: Vec<&[f64; 3]> = positions
        .iter()
        .filter(|p| p.iter().all(|x| x.is_finite()))
        .collect();
    let n = pts.len() as f64;
    let c = [0, 1, 2].map(|i| pts.iter().map(|p| p[i]).sum::<f64>() / n);
    let cov = faer::Mat::<f64>::from_fn(3, 3, |i, j| {
        pts.iter()
            .map(|p| (p[i] - c[i]) * (p[j] - c[j]))
            .sum::<f64>()
            / n
    });
    let evd = cov.self_adjoint_eigen(faer::Side::Lower).ok()?;
    let (u, s) = (evd.U(), evd.S());
    if !(s[2] > 0.0) {
        return None;
    }
    // faer orders the eigenvalues ascending: the largest extent is the last column.
    Some([2, 1, 0].map(|a| [u[(0, a)], u[(1, a)], u[(2, a)]]))
}

impl View {
    /// Two views fitted to the shape, so that meshes of any orientation are seen alike:
    /// along the thinnest principal axis (for a mirror-symmetric body, across its mirror
    /// plane or facing it), and a three-quarter view from above. Up is the
    /// longest axis when the shape is elongated (more than twice as long as it is wide:
    /// a standing person), else the middle one (a four-legged animal's height). Signs follow
    /// the file's axes (up has a positive y where it can), so a shape upright in its file
    /// stays upright. Falls back to [`View::FRONT`] and [`View::THREE_QUARTER`] for a
    /// degenerate point set.
    pub fn principal(positions: &[[f64; 3]]) -> [View; 2] {
        let Some([a1, a2, a3]) = principal_axes(positions) else {
            return [View::FRONT, View::THREE_QUARTER];
        };
        let extent = |a: [f64; 3]| {
            let (lo, hi) =
                positions
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                        let t = dot(*p, a);
                        (lo.min(t), hi.max(t))
                    });
            hi - lo
        };
        let (mut up, other) = if extent(a1) > 2.0 * extent(a2) {
            (a1, a2)
        } else {
            (a2, a1)
        };
        if up[1] < 0.0 {
            up = up.map(|x| -x);
        }
        // From above, between the thin axis and the other long one: an animal's back and
        // both flanks, a person's front and a side.
        let three_quarter = [0, 1, 2].map(|i| 0.55 * a3[i] + 0.6 * other[i] - 0.55 * up[i]);
        [
            View { dir: a3, up },
            View {
                dir: three_quarter,
                up,
            },
        ]
    }
}

/// An RGB image, row-major from the top-left, 3 bytes a pixel.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// `width · height · 3` bytes.
    pub rgb: Vec<u8>,
}

impl Image {
    /// The colour at pixel `(x, y)`.
    pub fn pixel(&self, x: usize, y: usize) -> [u8; 3] {
        let i = 3 * (y * self.width + x);
        [self.rgb[i], self.rgb[i + 1], self.rgb[i + 2]]
    }

    /// Encodes the image as PNG.
    ///
    /// # Errors
    /// The encoder failed (it does not on a well-formed image).
    pub fn png(&self) -> Result<Vec<u8>, image::ImageError> {
        use image::ImageEncoder;
        let mut out = Vec::new();
        image::codecs::png::PngEncoder::new(&mut out).write_image(
            &self.rgb,
            self.width as u32,
            self.height as u32,
            image::ColorType::Rgb8,
        )?;
        Ok(out)
    }
}

/// Options of [`render`].
#[derive(Clone, Copy, Debug)]
pub struct RenderOptions {
    /// Image width and height in pixels.
    pub size: (usize, usize),
    /// Background colour.
    pub background: [u8; 3],
    /// Share of the light that does not depend on the normal, in [0, 1].
    pub ambient: f64,
    /// Empty border, as a share of the image's smaller side.
    pub margin: f64,
}

impl Default for RenderOptions {
    fn default() -> Self {
        Self {
            size: (400, 400),
            background: [255, 255, 255],
            ambient: 0.35,
            margin: 0.05,
        }
    }
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn unit(a: [f64; 3]) -> Option<[f64; 3]> {
    let n = dot(a, a).sqrt();
    (n > 0.0 && n.is_finite()).then(|| [a[0] / n, a[1] / n, a[2] / n])
}

/// Renders triangles `faces` over `positions` with per-vertex `colours` (same length as
/// `positions`) seen along `view`. Degenerate triangles (zero area on screen or in space,
/// non-finite corners) draw nothing; an empty or degenerate mesh gives the background.
pub fn render(
    positions: &[[f64; 3]],
    faces: &[[u32; 3]],
    colours: &[[u8; 3]],
    view: View,
    opts: &RenderOptions,
) -> Image {
    let (w, h) = opts.size;
    let mut img = Image {
        width: w,
        height: h,
        rgb: opts.background.repeat(w * h),
    };
    let (Some(d), Some(up0)) = (unit(view.dir), unit(view.up)) else {
        return img;
    };
    // Screen axes: right = d × up, up = right × d.
    let Some(right) = unit(cross(d, up0)) else {
        return img;
    };
    let up = cross(right, d);
    // Fit the bounding sphere (centre of the box, radius to its farthest vertex).
    let finite = positions.iter().filter(|p| p.iter().all(|x| x.is_finite()));
    let (lo, hi) = finite.clone().fold(
        ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]),
        |(lo, hi), p| {
            (
                [0, 1, 2].map(|i| lo[i].min(p[i])),
                [0, 1, 2].map(|i| hi[i].max(p[i])),
            )
        },
    );
    if !(lo[0] <= hi[0]) {
        return img;
    }
    let c = [0, 1, 2].map(|i| 0.5 * (lo[i] + hi[i]));
    let r = finite
        .map(|p| dot(sub(*p, c), sub(*p, c)).sqrt())
        .fold(0.0, f64::max);
    if !(r > 0.0) {
        return img;
    }
    let side = w.min(h) as f64;
    let scale = 0.5 * side * (1.0 - 2.0 * opts.margin) / r;
    // Screen coordinates: x right, y down; depth along d (smaller is nearer).
    let screen: Vec<[f64; 3]> = positions
        .iter()
        .map(|p| {
            let q = sub(*p, c);
            [
                0.5 * w as f64 + scale * dot(q, right),
                0.5 * h as f64 - scale * dot(q, up),
                dot(q, d),
            ]
        })
        .collect();
    let mut depth = vec![f64::INFINITY; w * h];
    for f in faces {
        let [a, b, e] = f.map(|v| v as usize);
        if a.max(b).max(e) >= positions.len() {
            continue;
        }
        let (pa, pb, pc) = (screen[a], screen[b], screen[e]);
        let area = (pb[0] - pa[0]) * (pc[1] - pa[1]) - (pb[1] - pa[1]) * (pc[0] - pa[0]);
        if !(area.abs() > 1e-12) {
            continue;
        }
        let Some(n) = unit(cross(
            sub(positions[b], positions[a]),
            sub(positions[e], positions[a]),
        )) else {
            continue;
        };
        let light = opts.ambient + (1.0 - opts.ambient) * dot(n, d).abs();
        let x0 = pa[0].min(pb[0]).min(pc[0]).floor().max(0.0) as usize;
        let x1 = (pa[0].max(pb[0]).max(pc[0]).ceil() as usize).min(w);
        let y0 = pa[1].min(pb[1]).min(pc[1]).floor().max(0.0) as usize;
        let y1 = (pa[1].max(pb[1]).max(pc[1]).ceil() as usize).min(h);
        for y in y0..y1 {
            let py = y as f64 + 0.5;
            for x in x0..x1 {
                let px = x as f64 + 0.5;
                // Barycentric weights of the pixel centre.
                let wa = ((pb[0] - px) * (pc[1] - py) - (pb[1] - py) * (pc[0] - px)) / area;
                let wb = ((pc[0] - px) * (pa[1] - py) - (pc[1] - py) * (pa[0] - px)) / area;
                let wc = 1.0 - wa - wb;
                if wa < -1e-9 || wb < -1e-9 || wc < -1e-9 {
                    continue;
                }
                let z = wa * pa[2] + wb * pb[2] + wc * pc[2];
                let i = y * w + x;
                if z >= depth[i] {
                    continue;
                }
                depth[i] = z;
                let (ca, cb, cc) = (colours[a], colours[b], colours[e]);
                for (ch, out) in img.rgb[3 * i..3 * i + 3].iter_mut().enumerate() {
                    let col =
                        wa * f64::from(ca[ch]) + wb * f64::from(cb[ch]) + wc * f64::from(cc[ch]);
                    *out = (col * light).round().clamp(0.0, 255.0) as u8;
                }
            }
        }
    }
    img
}

#[cfg(test)]
mod tests {
    use super::*;

    fn opts(n: usize) -> RenderOptions {
        RenderOptions {
            size: (n, n),
            background: [0, 0, 0],
            ambient: 1.0,
            margin: 0.0,
        }
    }

    #[test]
    fn a_square_facing_the_camera_covers_the_pixels_of_its_image() {
        // The unit square at z = 0; its bounding sphere has radius √2/2, so with no margin
        // the square spans 1/√2 of the image, centred.
        let p = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ];
        let f = [[0, 1, 2], [0, 2, 3]];
        let white = [[255, 255, 255]; 4];
        let n = 100;
        let img = render(&p, &f, &white, View::FRONT, &opts(n));
        let half = 0.5 * n as f64 / std::f64::consts::SQRT_2;
        let (lo, hi) = (50.0 - half, 50.0 + half);
        let mut wrong = 0;
        for y in 0..n {
            for x in 0..n {
                let (cx, cy) = (x as f64 + 0.5, y as f64 + 0.5);
                let inside = cx > lo && cx < hi && cy > lo && cy < hi;
                let edge = (cx - lo).abs() < 1.0
                    || (cx - hi).abs() < 1.0
                    || (cy - lo).abs() < 1.0
                    || (cy - hi).abs() < 1.0;
                if !edge && (img.pixel(x, y) == [255, 255, 255]) != inside {
                    wrong += 1;
                }
            }
        }
        assert_eq!(wrong, 0, "pixels off the square's image");
    }

    #[test]
    fn the_nearer_of_two_overlapping_triangles_is_drawn_whatever_the_order() {
        // Two triangles covering the centre: red at z = 1 (nearer to an eye looking along
        // −z), blue at z = −1.
        let p = [
            [-1.0, -1.0, 1.0],
            [1.0, -1.0, 1.0],
            [0.0, 1.0, 1.0],
            [-1.0, -1.0, -1.0],
            [1.0, -1.0, -1.0],
            [0.0, 1.0, -1.0],
        ];
        let c = [
            [255, 0, 0],
            [255, 0, 0],
            [255, 0, 0],
            [0, 0, 255],
            [0, 0, 255],
            [0, 0, 255],
        ];
        for f in [[[0, 1, 2], [3, 4, 5]], [[3, 4, 5], [0, 1, 2]]] {
            let img = render(&p, &f, &c, View::FRONT, &opts(64));
            assert_eq!(img.pixel(32, 36), [255, 0, 0], "order {f:?}");
        }
        // From behind (looking along +z), blue is nearer.
        let back = View {
            dir: [0.0, 0.0, 1.0],
            up: [0.0, 1.0, 0.0],
        };
        let img = render(&p, &[[0, 1, 2], [3, 4, 5]], &c, back, &opts(64));
        assert_eq!(img.pixel(32, 36), [0, 0, 255]);
    }

    #[test]
    fn degenerate_triangles_and_meshes_draw_nothing_and_never_nan() {
        let bg = opts(16);
        // Collinear, repeated, out-of-range and non-finite corners.
        let p = [
            [0.0, 0.0, 0.0],
            [1.0, 1.0, 1.0],
            [2.0, 2.0, 2.0],
            [f64::NAN, 0.0, 0.0],
        ];
        let f = [[0, 1, 2], [0, 0, 1], [0, 1, 9], [0, 1, 3]];
        let img = render(&p, &f, &[[200; 3]; 4], View::FRONT, &bg);
        assert!(img.rgb.iter().all(|&b| b == 0), "something was drawn");
        // No vertex, one point, a view parallel to up: the background.
        for (pos, view) in [
            (vec![], View::FRONT),
            (vec![[1.0, 2.0, 3.0]], View::FRONT),
            (
                p[..3].to_vec(),
                View {
                    dir: [0.0, 1.0, 0.0],
                    up: [0.0, 1.0, 0.0],
                },
            ),
        ] {
            let img = render(&pos, &f[..1], &[[200; 3]; 3], view, &bg);
            assert!(img.rgb.iter().all(|&b| b == 0));
        }
    }

    #[test]
    fn shading_darkens_a_face_seen_at_a_grazing_angle() {
        let p = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        let o = RenderOptions {
            ambient: 0.0,
            ..opts(64)
        };
        let lit = |view| render(&p, &[[0, 1, 2]], &[[200; 3]; 3], view, &o);
        let front = lit(View::FRONT);
        let oblique = lit(View {
            dir: [0.8, 0.0, -0.6],
            up: [0.0, 1.0, 0.0],
        });
        let brightest = |img: &Image| img.rgb.iter().copied().max().unwrap();
        assert_eq!(brightest(&front), 200);
        assert_eq!(brightest(&oblique), 120, "200 · |n·d| = 200 · 0.6");
    }
}
