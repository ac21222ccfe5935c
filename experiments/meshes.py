"""Mesh helpers shared by the experiment scripts (numpy, scipy): an OFF reader, the edge
graph that Dijkstra geodesics run on, a dataset's mesh names and its mirror ground truth."""
import os

import numpy as np
import scipy.sparse as sp


def read_off(path):
    """Vertices `(n, 3)` and triangles `(f, 3)` of a triangle-only OFF file, or of a NOFF one
    (a normal after each vertex, as some poses of the held-out clone have)."""
    t = open(path).read().split()
    width = 6 if t[0] == "NOFF" else 3
    nv, nf = int(t[1]), int(t[2])
    V = np.array(t[4:4 + width * nv], float).reshape(nv, width)[:, :3]
    s = 4 + width * nv
    F = np.array(t[s:s + 4 * nf], int).reshape(nf, 4)[:, 1:]
    return V, F


def triangle_areas(V, F):
    """The area of each triangle `(f,)`, in the units of `V` squared."""
    return 0.5 * np.linalg.norm(np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]]), axis=1)


def edge_graph(V, F):
    """The symmetric sparse graph of the mesh edges, weighted by their lengths."""
    e = np.vstack([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]])
    w = np.linalg.norm(V[e[:, 0]] - V[e[:, 1]], axis=1)
    G = sp.coo_matrix((w, (e[:, 0], e[:, 1])), shape=(len(V),) * 2).tocsr()
    return G.maximum(G.T)


def mesh_names(data):
    """The meshes of a dataset folder laid out as `../shared/data/<set>`: `meshes/<name>.off`."""
    return sorted(f[:-4] for f in os.listdir(f"{data}/meshes") if f.endswith(".off"))


def mirror_pairs(data, name):
    """The self-symmetry ground truth of `corres/<name>.vts` / `.sym.vts` (1-based files) as
    0-based source and image vertex arrays."""
    a = np.loadtxt(f"{data}/corres/{name}.vts", int) - 1
    b = np.loadtxt(f"{data}/corres/{name}.sym.vts", int) - 1
    return a, b
