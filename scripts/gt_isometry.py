#!/usr/bin/env python3
"""How isometric, and how much an involution, a dataset's ground-truth mirror is, next to ours.

For each shape of a semi-dense dataset (`faust_5k`, `tosca_5k`, `tosca_noniso_5k`: `.vts` and
`.sym.vts`, 1-based), on 300 random ground-truth samples a_i (seed 0):

  distortion   mean |d(a_i, a_j) - d(T a_i, T a_j)| / sqrt(area) over all sample pairs, for the
               ground truth (T a_i = its mirror image b_i) and for symflow's symmetry 0;
  involution   the ground truth's own mean d(a, GT(GT(a))) / sqrt(area), where GT(GT(a)) is read
               through a sample lying on the image vertex (GT is given on samples only).

d is the edge-path (Dijkstra) geodesic. A ground truth that is less isometric than the map it
scores says an isometry-seeking method cannot reach it by being more isometric.

usage: python scripts/gt_isometry.py DATASET RUN_DIR [DATA_DIR]
Needs numpy and scipy (the peer venv of ../shared/bench/README.md has them).
"""
import os
import sys

import numpy as np
import scipy.sparse as sp
import scipy.sparse.csgraph as cg


def read_off(path):
    tok = open(path).read().split()
    n, f = int(tok[1]), int(tok[2])
    v = np.array(tok[4:4 + 3 * n], float).reshape(n, 3)
    faces = np.array(tok[4 + 3 * n:4 + 3 * n + 4 * f], int).reshape(f, 4)[:, 1:]
    return v, faces


def main():
    dataset, run = sys.argv[1], sys.argv[2]
    data = sys.argv[3] if len(sys.argv) > 3 else os.path.join(os.path.dirname(__file__), '../../shared/data')
    root = f'{data}/{dataset}'
    print(f"{'item':12s} {'GT distortion':>14s} {'ours':>8s} {'GT involution':>14s}")
    rows = []
    for item in sorted(os.listdir(run)):
        if not os.path.exists(f'{run}/{item}/symmetry-0.map'):
            continue
        v, f = read_off(f'{root}/meshes/{item}.off')
        e = np.vstack([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
        w = np.linalg.norm(v[e[:, 0]] - v[e[:, 1]], axis=1)
        g = sp.coo_matrix((w, (e[:, 0], e[:, 1])), shape=(len(v),) * 2).tocsr()
        g = g.maximum(g.T)
        scale = np.sqrt(0.5 * np.linalg.norm(np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]]), axis=1).sum())
        vts = np.loadtxt(f'{root}/corres/{item}.vts', int) - 1
        sym = np.loadtxt(f'{root}/corres/{item}.sym.vts', int) - 1
        ours = np.array(open(f'{run}/{item}/symmetry-0.map').read().split(), int)
        pick = np.random.default_rng(0).choice(len(vts), min(300, len(vts)), replace=False)
        a, b = vts[pick], sym[pick]
        t = ours[a]
        da = cg.dijkstra(g, indices=a)
        d_a = da[:, a] / scale
        d_b = cg.dijkstra(g, indices=b)[:, b] / scale
        d_t = cg.dijkstra(g, indices=t)[:, t] / scale
        first = {}
        for k, x in enumerate(vts):
            first.setdefault(x, k)
        back = [(i, sym[first[b[i]]]) for i in range(len(a)) if b[i] in first]
        inv = np.mean([da[i, y] / scale for i, y in back])
        row = (np.abs(d_a - d_b).mean(), np.abs(d_a - d_t).mean(), inv)
        rows.append(row)
        print(f'{item:12s} {row[0]:14.4f} {row[1]:8.4f} {row[2]:14.4f}')
    if rows:
        m = np.mean(rows, axis=0)
        print(f"{'mean':12s} {m[0]:14.4f} {m[1]:8.4f} {m[2]:14.4f}   ({len(rows)} shapes)")


if __name__ == '__main__':
    main()
