"""How isometric is the FAUST mirror ground truth, and where does a spectral map refined for
isometry go when it starts *on* the ground truth?

For each `faust_5k` mesh: the GT's round trip (GT∘GT, which should be the identity), the
isometric distortion of the GT and of symflow's symmetry 0 on the same 300 GT samples
(mean |d(a_i, a_j) − d(T a_i, T a_j)| / √area), the error of the GT fitted as a functional
map at k = 100 (the best a k = 100 spectral map can represent), and that oracle after 6 of
ZoomOut's dense iterations (`C = Φᵀ M Φ[T]`, orthogonal projection, nearest neighbour), as
symflow's fmap stage runs them. Last, the error of a mirror in space: the reflection through
the plane fitted to the GT pairs (normal: the principal direction of a − T a, through the
pairs' midpoints), snapped to the nearest vertex. On some rest poses it is closer to the
annotation than symflow's intrinsic map (tr_reg_000: 0.0102 against 0.0235; tr_reg_050:
0.0174 against 0.0226), a sign that the annotation is a mirror of the template in space
more than an isometry of each scan; on raised arms it is far off (tr_reg_015: 0.118). Geodesics are Dijkstra on the edges (a little above the
heat method's that `symflow eval` uses), errors over √area.

Usage (numpy and scipy, e.g. the peer venv of ../shared/bench):
    symflow run pipelines/symmetry.ron ../shared/data/faust_5k/meshes --out RUN
    python experiments/faust_gt_isometry.py --symflow target/release/symflow --run RUN \
        --data ../shared/data/faust_5k
"""
import argparse, subprocess, tempfile
import numpy as np, scipy.sparse.csgraph as cg
from scipy.spatial import cKDTree

from meshes import edge_graph, mesh_names, mirror_pairs, read_off, triangle_areas


def errors(G, T, a, b, scale):
    img = T[a]
    u, inv = np.unique(img, return_inverse=True)
    d = cg.dijkstra(G, indices=u)
    return d[inv, b] / scale


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--symflow", required=True)
    ap.add_argument("--run", required=True)
    ap.add_argument("--data", required=True)
    ap.add_argument("--k", type=int, default=100)
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    names = mesh_names(args.data)
    cols = ("mesh  gt_roundtrip  gt_distortion  our_distortion  our_error  oracle_k  "
            "oracle_zoomout  plane_mirror")
    print(cols)
    rows = []
    for name in names:
        V, F = read_off(f"{args.data}/meshes/{name}.off")
        G = edge_graph(V, F)
        tri = triangle_areas(V, F)
        scale = np.sqrt(tri.sum())
        mass = np.zeros(len(V))
        np.add.at(mass, F.ravel(), np.repeat(tri / 3, 3))
        mass /= mass.sum()
        a, b = mirror_pairs(args.data, name)
        ours = np.loadtxt(f"{args.run}/{name}/symmetry-0.map", int)
        # GT as a vertex map (first pair of each source), and its round trip.
        gt = -np.ones(len(V), int)
        for x, y in zip(a[::-1], b[::-1]):
            gt[x] = y
        back = gt[b] >= 0
        rt = errors(G, gt, b[back], a[back], scale).mean()
        # Distortion of the GT and of our map on the same 300 GT samples.
        pick = rng.choice(len(a), 300, replace=False)
        A, B, O = a[pick], b[pick], ours[a[pick]]
        iu = np.triu_indices(300, 1)
        dA = cg.dijkstra(G, indices=A)[:, A]
        dist = lambda X: np.abs(dA - cg.dijkstra(G, indices=X)[:, X])[iu].mean() / scale
        # The oracle: the GT fitted as a functional map, then ZoomOut's dense iterations.
        with tempfile.TemporaryDirectory() as tmp:
            npy = f"{tmp}/phi.npy"
            subprocess.run([args.symflow, "eigs", f"{args.data}/meshes/{name}.off", "-k", str(args.k),
                            "--vectors", npy, "-q"], check=True,
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            P = np.load(npy)
        tree = cKDTree(P)
        C = np.linalg.lstsq(P[a], P[b], rcond=None)[0]
        T = tree.query(P @ C)[1]
        oracle = errors(G, T, a, b, scale).mean()
        for _ in range(6):
            U, _, Wt = np.linalg.svd(P.T @ (mass[:, None] * P[T]))
            T = tree.query(P @ (U @ Wt))[1]
        zoom = errors(G, T, a, b, scale).mean()
        # A mirror in space through the plane fitted to the GT pairs.
        n = np.linalg.eigh((V[a] - V[b]).T @ (V[a] - V[b]))[1][:, -1]
        h = V @ n - (0.5 * (V[a] + V[b]) @ n).mean()
        plane = cKDTree(V).query(V - 2 * h[:, None] * n[None, :])[1]
        row = (rt, dist(B), dist(O), errors(G, ours, a, b, scale).mean(), oracle, zoom,
               errors(G, plane, a, b, scale).mean())
        rows.append(row)
        print(name, " ".join(f"{x:.4f}" for x in row), flush=True)
    print("mean", " ".join(f"{x:.4f}" for x in np.mean(rows, axis=0)))


if __name__ == "__main__":
    main()
