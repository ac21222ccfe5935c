#!/usr/bin/env python3
"""How far two ground truths of one shape disagree: TOSCA high-res landmarks vs BCICP's dense mirror.

`tosca_hires` scores symmetry 0 on 21-46 hand-placed landmarks per class (left/right pairs and
on-axis points, Kim, Lipman & Funkhouser 2011). `tosca_5k` holds the same TOSCA shapes,
remeshed, with a dense mirror map from another source (Ren et al. 2018, BCICP). This script
carries BCICP's mirror onto the high-res mesh (rigid ICP of the remeshed shape onto the
high-res one, nearest vertices both ways), scores it on the high-res landmarks exactly as
symflow's map is scored, and prints both. Both use edge-path (Dijkstra) geodesics on the
high-res mesh over sqrt(area), so they are comparable with each other (not with `symflow
eval`'s heat-method figures, which are about 10 % lower).

A ground-truth map scoring about as badly as ours says the landmarks, not the map, set the
error floor of this dataset.

usage: python experiments/tosca_hires_floor.py RUN_DIR [DATA_DIR]
  RUN_DIR   a `symflow run` output over ../shared/data/tosca_hires/meshes
  DATA_DIR  ../shared/data by default
Needs numpy and scipy (the peer venv of ../shared/bench/README.md has them).
"""
import os
import sys

import numpy as np
import scipy.sparse.csgraph as cg
from scipy.spatial import cKDTree

from meshes import edge_graph, read_off, triangle_areas


def area(v, f):
    return triangle_areas(v, f).sum()


def icp(x, target, iters=40):
    """x rigidly moved onto target (rotation + translation, nearest points)."""
    tree = cKDTree(target)
    for _ in range(iters):
        _, nn = tree.query(x)
        y = target[nn]
        mx, my = x.mean(0), y.mean(0)
        u, _, wt = np.linalg.svd((x - mx).T @ (y - my))
        if np.linalg.det(u @ wt) < 0:
            u[:, -1] *= -1
        x = (x - mx) @ (u @ wt) + my
    return x


def landmarks(data, cls):
    pid = [int(l.split()[0]) for l in open(f'{data}/tosca_hires/corrs/{cls}.pid') if l.strip()]
    src, axis, blank = [], [], False
    for line in open(f'{data}/tosca_hires/corrs/{cls}.sym.info'):
        if not line.strip():
            blank = True
            continue
        if blank:
            axis.append(int(line))
        else:
            a, b = map(int, line.split())
            src += [(a, b), (b, a)]
    return pid, src + [(a, a) for a in axis]


def main():
    run = sys.argv[1]
    data = sys.argv[2] if len(sys.argv) > 2 else os.path.join(os.path.dirname(os.path.abspath(__file__)), '../../shared/data')
    print(f"{'item':10s} {'align':>7s} {'BCICP mirror':>13s} {'symflow':>8s}")
    rows = []
    for item in sorted(os.listdir(run)):
        lo = f'{data}/tosca_5k/meshes/{item}.off'
        if not os.path.exists(f'{run}/{item}/symmetry-0.map') or not os.path.exists(lo):
            continue
        cls = ''.join(c for c in item if not c.isdigit())
        vh, fh = read_off(f'{data}/tosca_hires/meshes/{item}.off')
        vt, ft = read_off(lo)
        s = np.sqrt(area(vt, ft) / area(vh, fh))
        vh_al = icp((vh - vh.mean(0)) * s + vt.mean(0), vt)
        d, to_lo = cKDTree(vt).query(vh_al)
        align = d.mean() / np.sqrt(area(vt, ft))
        if align > 0.01:  # a different pose or a failed alignment: no comparison
            print(f'{item:10s} {align:7.4f}  not aligned, skipped')
            continue
        vts = np.loadtxt(f'{data}/tosca_5k/corres/{item}.vts', int) - 1
        sym = np.loadtxt(f'{data}/tosca_5k/corres/{item}.sym.vts', int) - 1
        _, nearest_sample = cKDTree(vt[vts]).query(vt)
        mirror_lo = sym[nearest_sample]
        to_hi = cKDTree(vh_al)
        pid, pairs = landmarks(data, cls)
        dist = cg.dijkstra(edge_graph(vh, fh), indices=[pid[b] for _, b in pairs]) / np.sqrt(area(vh, fh))
        ours = np.array(open(f'{run}/{item}/symmetry-0.map').read().split(), int)
        gt = [to_hi.query(vt[mirror_lo[to_lo[pid[a]]]])[1] for a, _ in pairs]
        e_gt = np.mean([dist[i, gt[i]] for i in range(len(pairs))])
        e_ours = np.mean([dist[i, ours[pid[a]]] for i, (a, _) in enumerate(pairs)])
        rows.append((e_gt, e_ours))
        print(f'{item:10s} {align:7.4f} {e_gt:13.4f} {e_ours:8.4f}')
    if rows:
        g, o = np.mean(rows, axis=0)
        print(f"{'mean':10s} {'':7s} {g:13.4f} {o:8.4f}   ({len(rows)} shapes)")


if __name__ == '__main__':
    main()
