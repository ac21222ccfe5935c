"""Which mirror of a SHREC'07 mechanical part does each global symmetry of symflow name?

A class-17 part (objects 321-340) carries its landmarks as four rings of four corners, each
ring numbered clockwise (`c17.info`), and the class's pairs (`17.sym.info`) are 0<->1, 2<->3
in every ring: the ground truth is the mirror that swaps the first and second corner. Many of
these parts are square prisms (dihedral group D4: two face mirrors, two diagonal mirrors, the
turns), where which face mirror swaps "the first and second corner" depends only on the
corner the annotator numbered first.

For each part this prints:
- the mean distance (over the bounding-box diagonal) from the part's vertices, mirrored in
  each of five planes through the centroid (normals x, y, z, x+z, x-z), to the nearest vertex:
  about 0.01 where the plane is a mirror of the part in space;
- for each of the first four global symmetries of the run, the permutation of each ring's
  corners it makes (the nearest corner to each corner's image), e.g. "1032" (the ground
  truth's face mirror), "3210" (the other face mirror), "2103" or "0321" (a diagonal mirror,
  two corners fixed), "2301" (the half turn), "1230" (a quarter turn).

Usage (numpy and scipy, e.g. the peer venv of ../shared/bench):
    experiments/heldout.sh CLONE heldout
    symflow --threads 2 run default heldout/shrec07/meshes --out RUN --keep-going
    python experiments/shrec07_corner_mirrors.py --data heldout/shrec07 --run RUN
"""
import argparse
import json
import os

import numpy as np
from scipy.spatial import cKDTree

from meshes import read_off

PLANES = {"x": [1, 0, 0], "y": [0, 1, 0], "z": [0, 0, 1], "x+z": [1, 0, 1], "x-z": [1, 0, -1]}


def plane_residuals(V):
    """Mean nearest-vertex distance of V mirrored in each plane of PLANES, over the diagonal."""
    X = V - V.mean(0)
    tree = cKDTree(X)
    diag = np.linalg.norm(np.ptp(X, 0))
    out = {}
    for name, n in PLANES.items():
        n = np.asarray(n, float) / np.linalg.norm(n)
        d, _ = tree.query(X - 2 * np.outer(X @ n, n))
        out[name] = d.mean() / diag
    return out


def corner_permutations(V, corners, vmap):
    """Per ring of four corners: the corner nearest to each corner's image, as a string."""
    rings = []
    for r in range(len(corners) // 4):
        ring = corners[4 * r:4 * r + 4]
        img = V[vmap[ring]]
        d = np.linalg.norm(img[:, None, :] - V[ring][None], axis=2)
        rings.append("".join(str(i) for i in d.argmin(1)))
    return "/".join(rings)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--data", required=True, help="held-out SHREC'07 folder (meshes/, corrs/)")
    ap.add_argument("--run", required=True, help="symflow run output folder")
    args = ap.parse_args()
    print("object  " + "  ".join(PLANES) + "  | symmetries (id kind: corner permutation)")
    for oid in range(321, 341):
        mesh = os.path.join(args.data, "meshes", f"{oid}.off")
        vts = os.path.join(args.data, "corrs", f"{oid}.vts")
        sym = os.path.join(args.run, str(oid), "symmetries.json")
        if not (os.path.exists(mesh) and os.path.exists(vts) and os.path.exists(sym)):
            continue
        V, _ = read_off(mesh)
        corners = np.atleast_2d(np.loadtxt(vts))[:, 0].astype(int)
        res = plane_residuals(V)
        syms = []
        for s in json.load(open(sym))["symmetries"]:
            if s["kind"] == "partial" or len(syms) == 4:
                continue
            vmap = np.loadtxt(os.path.join(args.run, str(oid), s["map_file"])).astype(int)
            syms.append(f"{s['id']} {s['kind']}: {corner_permutations(V, corners, vmap)}")
        print(f"{oid}  " + "  ".join(f"{res[p]:.4f}" for p in PLANES) + "  | " + ", ".join(syms))


if __name__ == "__main__":
    main()
