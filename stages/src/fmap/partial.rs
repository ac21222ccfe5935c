//! The map of a partial symmetry (paper §III-H: "a local region around each point"). The
//! region is, by default, the vertices within the cover radius of the voted samples (the
//! votes already stop where the parts stop being isometric), or else the vertices within
//! biharmonic radius `r` of the voted pairs, grown by a factor while the map stays isometric.
//! Inside it, `T(v)` is the vertex whose distances to the swapped landmarks best match `v`'s
//! distances to the landmarks (`d(v, x_i) ≈ d(Tv, x′_i)` and `d(v, x′_i) ≈ d(Tv, x_i)`, which
//! an isometric involution satisfies exactly). Vertices outside the region map to −1.

use serde::{Deserialize, Serialize};

use super::nn::{descend, nearest_rows};
use crate::bdm::Embedding;
use crate::geodesic::EdgeGraph;

/// Which vertices a partial symmetry is defined on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum PartialRegion {
    /// The vertices within the cover radius of the pairs' ends: the largest biharmonic
    /// distance from a pair end to a vertex of its sample cell (nearest sample along the
    /// edges). The cells themselves are ragged and move with the sampling; balls of their
    /// cover radius are steadier (Fig. 7 repeatability at overlap 0.75: 0.64–1.00 against
    /// 0–0.40 for the bare cells, over the four shapes of `bench paper --exp fig7`).
    Cover,
    /// A biharmonic ball around the pairs' ends grown while the map stays isometric
    /// (`r0`, `growth`, `max_steps`, `max_distortion`).
    Grown,
}

/// Region parameters (radii are fractions of the biharmonic diameter).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PartialOptions {
    /// How the region is chosen.
    pub region: PartialRegion,
    /// Starting radius.
    pub r0: f64,
    /// Factor per growth step.
    pub growth: f64,
    /// Growth steps at most.
    pub max_steps: usize,
    /// Growth stops before the distortion (mean |d(a,b) − d(Ta,Tb)| / diameter on probe
    /// vertices) exceeds this.
    pub max_distortion: f64,
    /// Probe vertices used to measure distortion while growing.
    pub probe: usize,
    /// Largest region mapped by exact search; larger ones by descent from exact seeds.
    pub exact_max: usize,
}

impl Default for PartialOptions {
    fn default() -> Self {
        Self {
            region: PartialRegion::Cover,
            r0: 0.08,
            growth: 1.25,
            max_steps: 10,
            max_distortion: 0.03,
            probe: 150,
            exact_max: 8000,
        }
    }
}

/// A partial map.
pub struct PartialMap {
    /// `T(v)` or −1 outside the region, `(n_verts,)`.
    pub map: Vec<i32>,
    /// The region's vertices, ascending.
    pub region: Vec<u32>,
    /// Its radius (biharmonic units): the grown ball's, or the cover radius.
    pub radius: f64,
    /// Distortion measured on the probes of the final region.
    pub probe_distortion: f64,
}

struct Landmarks {
    /// `(2p, n)`: distances from x_1..x_p then x′_1..x′_p.
    dist: Vec<Vec<f64>>,
    p: usize,
}

impl Landmarks {
    fn features(&self, verts: &[u32], swapped: bool) -> Vec<f64> {
        let p2 = 2 * self.p;
        let mut out = vec![0.0; verts.len() * p2];
        for (i, &v) in verts.iter().enumerate() {
            for j in 0..p2 {
                let src = if swapped { (j + self.p) % p2 } else { j };
                out[i * p2 + j] = self.dist[src][v as usize];
            }
        }
        out
    }

    fn map(&self, queries: &[u32], region: &[u32]) -> Vec<u32> {
        let f = self.features(queries, false);
        let g = self.features(region, true);
        nearest_rows(&f, &g, 2 * self.p)
            .into_iter()
            .map(|i| region[i as usize])
            .collect()
    }
}

/// Mean `|d(a,b) − d(Ta,Tb)| / diameter` over all pairs of `verts` (biharmonic distance).
pub fn distortion(emb: &Embedding, verts: &[u32], images: &[u32]) -> f64 {
    let m = verts.len();
    if m < 2 || emb.diameter <= 0.0 {
        return 0.0;
    }
    let (a, b) = (emb.gram_distances(verts), emb.gram_distances(images));
    let sum: f64 = (0..m)
        .flat_map(|i| (i + 1..m).map(move |j| (i, j)))
        .map(|(i, j)| (a[i * m + j] - b[i * m + j]).abs())
        .sum();
    sum / (m * (m - 1) / 2) as f64 / emb.diameter
}

/// At most `count` vertices of `region`, evenly spaced through it.
pub(crate) fn probes(region: &[u32], count: usize) -> Vec<u32> {
    if region.len() <= count {
        return region.to_vec();
    }
    (0..count)
        .map(|i| region[i * region.len() / count])
        .collect()
}

/// The partial map of the symmetry swapping `pairs`.
/// `graph` is the mesh's edge graph (used on regions larger than `opts.exact_max`); `cell`
/// gives every vertex's nearest sample vertex along the edges (`u32::MAX` if none), `(n_verts,)`,
/// and is read for `PartialRegion::Cover`.
pub fn partial_map(
    emb: &Embedding,
    graph: &EdgeGraph,
    pairs: &[[u32; 2]],
    cell: &[u32],
    opts: &PartialOptions,
) -> PartialMap {
    let n = emb.n_verts;
    let p = pairs.len();
    let dist: Vec<Vec<f64>> = (0..2)
        .flat_map(|side| pairs.iter().map(move |q| q[side]))
        .map(|v| emb.distances_from(v as usize))
        .collect();
    let near: Vec<f64> = (0..n)
        .map(|v| dist.iter().map(|d| d[v]).fold(f64::INFINITY, f64::min))
        .collect();
    let lm = Landmarks { dist, p };
    let region_at =
        |r: f64| -> Vec<u32> { (0..n as u32).filter(|&v| near[v as usize] < r).collect() };
    let probe_of = |region: &[u32]| {
        let pr = probes(region, opts.probe);
        let img = lm.map(&pr, region);
        distortion(emb, &pr, &img)
    };
    let (mut radius, steps) = match opts.region {
        PartialRegion::Cover => {
            let ends: std::collections::HashSet<u32> = pairs.iter().flatten().copied().collect();
            // The cells' cover radius: the farthest a cell vertex is from the pair ends.
            let r = (0..n)
                .filter(|&v| ends.contains(&cell[v]))
                .map(|v| near[v])
                .fold(0.0, f64::max);
            (r * (1.0 + 1e-12), 0)
        }
        PartialRegion::Grown => (opts.r0 * emb.diameter, opts.max_steps),
    };
    let mut region = region_at(radius);
    let mut probe_distortion = probe_of(&region);
    for _ in 0..steps {
        if region.len() == n {
            break;
        }
        let r2 = radius * opts.growth;
        let grown = region_at(r2);
        let d2 = probe_of(&grown);
        if d2 > opts.max_distortion {
            break;
        }
        (radius, region, probe_distortion) = (r2, grown, d2);
    }
    let images = if region.len() <= opts.exact_max {
        lm.map(&region, &region)
    } else {
        // Exact on evenly spaced seeds, then greedy descent over the mesh graph from the image
        // of each vertex's nearest seed (the landmark features vary smoothly along the mesh).
        let seeds = probes(&region, opts.exact_max / 4);
        let seed_img = lm.map(&seeds, &region);
        let all: Vec<u32> = (0..n as u32).collect();
        let g_all = lm.features(&all, true);
        let f_reg = lm.features(&region, false);
        let label = graph.voronoi(&seeds);
        let p2 = 2 * p;
        use rayon::prelude::*;
        region
            .par_iter()
            .enumerate()
            .map(|(i, &v)| {
                let l = label[v as usize];
                let start = if l == u32::MAX {
                    v
                } else {
                    seed_img[l as usize]
                };
                descend(graph, &g_all, p2, &f_reg[i * p2..(i + 1) * p2], &[start])
            })
            .collect()
    };
    let mut map = vec![-1i32; n];
    for (&v, &t) in region.iter().zip(&images) {
        map[v as usize] = t as i32;
    }
    PartialMap {
        map,
        region,
        radius,
        probe_distortion,
    }
}
