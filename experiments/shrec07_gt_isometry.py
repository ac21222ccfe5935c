"""How isometric is each SHREC'07 reflection ground truth, and how isometric is symflow's map?

For every SHREC'07 watertight mesh with reflection pairs (classes 1, 3, 4, 5, 9, 12, 20): the
isometric distortion of the ground-truth mirror on its landmarks, mean and max over landmark
pairs (i, j) of |d(a_i, a_j) − d(T a_i, T a_j)| / diameter, T the landmark mirror (pairs
swapped, fixed landmarks kept), d Dijkstra on the edges. A shape whose ground truth is far
from an isometry cannot be matched by a method that looks for the most isometric map.
With `--run`, also the same distortion of symflow's symmetry 0 on the same landmarks (its
images in place of T a_i), and the fraction of pairs it sends within 0.25 √area of their mate
(Dijkstra, so a little above `symflow eval`'s heat-method numbers).

Usage (numpy and scipy, e.g. the peer venv of ../shared/bench):
    symflow run pipelines/symmetry.ron ../shared/data/shrec07_watertight/meshes --out RUN
    python experiments/shrec07_gt_isometry.py --data ../shared/data/shrec07_watertight [--run RUN]
"""
import argparse
import os

import numpy as np
import scipy.sparse.csgraph as cg

from meshes import edge_graph, read_off, triangle_areas

CLASSES = {1: [1, 3, 12], 3: [41, 44, 48], 4: [61, 62, 74], 5: [81, 83, 92],
           9: [162, 165, 177], 12: [221, 224, 229], 20: [381, 384, 393]}


def mirror(data, cls):
    """Landmark number -> its mirror landmark (pairs swapped, fixed points kept)."""
    img = {}
    for line in open(os.path.join(data, 'corrs', f'{cls}.sym.info')):
        orbit = [int(x) for x in line.split()]
        if len(orbit) == 2:
            img[orbit[0]], img[orbit[1]] = orbit[1], orbit[0]
        elif len(orbit) == 1:
            img[orbit[0]] = orbit[0]
    return img


def distortion(D, src, dst, diam):
    """Mean and max of |D[src_i, src_j] − D[dst_i, dst_j]| / diam (D among landmarks)."""
    dd = np.abs(D[np.ix_(src, src)] - D[np.ix_(dst, dst)]) / diam
    return dd.mean(), dd.max()


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--data', required=True, help='the shrec07_watertight folder')
    ap.add_argument('--run', help='a symflow run over its meshes (the --out folder)')
    args = ap.parse_args()
    print(f"{'class':>5} {'item':>4} {'GT mean':>8} {'GT max':>7}"
          + (f" {'ours mean':>9} {'ours max':>8} {'<=0.25':>6}" if args.run else ''))
    for cls, items in CLASSES.items():
        img = mirror(args.data, cls)
        for item in items:
            V, F = read_off(os.path.join(args.data, 'meshes', f'{item}.off'))
            G = edge_graph(V, F)
            vts = [int(l.split()[0]) for l in open(os.path.join(args.data, 'corrs', f'{item}.vts'))
                   if l.strip()]
            keep = [i for i in range(len(vts)) if i in img]
            lm = [vts[i] for i in keep]
            pos = {i: n for n, i in enumerate(keep)}
            gt = [pos[img[i]] for i in keep]
            row = f'{cls:5d} {item:4d}'
            if args.run:
                T = np.loadtxt(os.path.join(args.run, str(item), 'symmetry-0.map'), int)
                ours = [int(T[v]) for v in lm]
                D = cg.dijkstra(G, indices=lm + ours)
            else:
                D = cg.dijkstra(G, indices=lm)
            diam = D[0].max()
            n = len(lm)
            m, x = distortion(D[:, lm][:n], list(range(n)), gt, diam)
            row += f' {m:8.3f} {x:7.3f}'
            if args.run:
                cols = lm + ours
                Dall = D[:, cols]
                m, x = distortion(Dall, list(range(n)), [n + i for i in range(n)], diam)
                area = triangle_areas(V, F).sum()
                err = [D[n + i, lm[gt[i]]] / np.sqrt(area) for i in range(n) if gt[i] != i]
                row += f' {m:9.3f} {x:8.3f} {np.mean(np.array(err) <= 0.25):6.2f}'
            print(row)


if __name__ == '__main__':
    main()
