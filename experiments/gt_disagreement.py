"""Where symflow's symmetry 0 and a dense mirror ground truth disagree, which of the two is
the more isometric there?

For each mesh of a dataset with `.vts` / `.sym.vts` ground truth (`tosca_5k`, `faust_5k`,
`tosca_noniso_5k`): the geodesic error of symflow's map at every ground-truth sample, the
samples where it is above `--apart` (0.04 √area: several edges on a 5k mesh), their share of
the mesh's mean error, and on those samples and on the others the isometric distortion of
both maps: mean |d(a_i, a_j) − d(T a_i, T a_j)| / √area over pairs of up to 150 samples of
the part with 300 samples of the whole mesh. Geodesics are Dijkstra on the edges, which runs
above the heat method `symflow eval` uses; both maps are measured the same way, so the
comparison holds where the absolute figures do not.

Usage (numpy and scipy, e.g. the peer venv of ../shared/bench):
    symflow run pipelines/symmetry.ron ../shared/data/tosca_5k/meshes --out RUN
    python experiments/gt_disagreement.py --run RUN --data ../shared/data/tosca_5k
"""
import argparse
import numpy as np, scipy.sparse.csgraph as cg

from meshes import edge_graph, mesh_names, mirror_pairs, read_off, triangle_areas


def distortion(G, rows, cols, T, scale):
    """Mean |d(r, c) − d(T r, T c)| / scale over rows × cols (vertex indices)."""
    d0 = cg.dijkstra(G, indices=rows)[:, cols]
    d1 = cg.dijkstra(G, indices=T[rows])[:, T[cols]]
    return np.abs(d0 - d1).mean() / scale


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--run", required=True)
    ap.add_argument("--data", required=True)
    ap.add_argument("--apart", type=float, default=0.04)
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    names = mesh_names(args.data)
    print("mesh  mean_error  apart_fraction  apart_share_of_error  "
          "apart_distortion_ours  apart_distortion_gt  rest_distortion_ours  rest_distortion_gt")
    for name in names:
        V, F = read_off(f"{args.data}/meshes/{name}.off")
        G = edge_graph(V, F)
        tri = triangle_areas(V, F)
        scale = np.sqrt(tri.sum())
        a, b = mirror_pairs(args.data, name)
        ours = np.loadtxt(f"{args.run}/{name}/symmetry-0.map", int)
        img, inv = np.unique(ours[a], return_inverse=True)
        err = cg.dijkstra(G, indices=img)[inv, b] / scale
        # The GT as a vertex map on its samples (the first pair of each source).
        gt = np.arange(len(V))
        for x, y in zip(a[::-1], b[::-1]):
            gt[x] = y
        apart = err > args.apart
        whole = a[rng.choice(len(a), 300, replace=False)]
        row = [err.mean(), apart.mean(), err[apart].sum() / max(err.sum(), 1e-12)]
        for part in (apart, ~apart):
            idx = np.flatnonzero(part)
            if len(idx) == 0:
                row += [np.nan, np.nan]
                continue
            src = a[rng.choice(idx, min(150, len(idx)), replace=False)]
            row += [distortion(G, src, whole, ours, scale), distortion(G, src, whole, gt, scale)]
        print(name, " ".join(f"{x:.4f}" for x in row), flush=True)


if __name__ == "__main__":
    main()
