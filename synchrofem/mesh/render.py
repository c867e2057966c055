"""PNG renders of meshes: matplotlib Poly3DCollection of the boundary triangles (corner nodes),
coloured by part, shaded by the face normal (no display needed)."""

from __future__ import annotations

from pathlib import Path

import meshio
import numpy as np  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Poly3DCollection  # noqa: E402

from synchrofem.plotting import plt
from synchrofem.store import atomic_savefig  # noqa: E402


def outer_faces(tets: np.ndarray) -> np.ndarray:
    """Corner triangles that belong to one tetrahedron only (``tets``: (n, >=4) connectivity)."""
    t = tets[:, :4]
    f = np.vstack([t[:, [0, 1, 2]], t[:, [0, 3, 1]], t[:, [1, 3, 2]], t[:, [2, 3, 0]]])
    _, inv, cnt = np.unique(np.sort(f, axis=1), axis=0, return_inverse=True, return_counts=True)
    return f[cnt[inv.ravel()] == 1]


def boundary_triangles(mesh):
    """Outer faces of every tetra10 block (corner nodes), with the index of their part."""
    faces_all, owner = [], []
    for i, blk in enumerate(b for b in mesh.cells if b.type == "tetra10"):
        f = outer_faces(blk.data)
        faces_all.append(f)
        owner.append(np.full(len(f), i))
    return np.vstack(faces_all), np.concatenate(owner)


def part_submesh(mesh, keys):
    """The tetra10 cells of the volumes ``part:<key>`` (keys) with only their nodes."""
    tags = {int(mesh.field_data[f"part:{k}"][0]) for k in keys if f"part:{k}" in mesh.field_data}
    cells = [blk.data for blk, ph in zip(mesh.cells, mesh.cell_data["gmsh:physical"])
             if blk.type == "tetra10" and int(ph[0]) in tags]
    if not cells:
        raise KeyError(f"no volume part:{keys} in the mesh")
    conn = np.vstack(cells)
    used, inv = np.unique(conn, return_inverse=True)
    return meshio.Mesh(mesh.points[used], [("tetra10", inv.reshape(conn.shape))])


def equal_axes(ax, points) -> None:
    """Equal scales on the three axes of a 3D plot, centred on ``points`` (n, 3)."""
    lo, hi = points.min(0), points.max(0)
    c, r = (lo + hi) / 2, (hi - lo).max() / 2
    ax.set_xlim(c[0] - r, c[0] + r)
    ax.set_ylim(c[1] - r, c[1] + r)
    ax.set_zlim(c[2] - r, c[2] + r)


def render(mesh, path: Path, title: str = "", cut_half: bool = True) -> Path:
    """Isometric view; with ``cut_half`` only faces with z >= 0 are drawn (see inside)."""
    faces, owner = boundary_triangles(mesh)
    P = mesh.points * 1e3
    tri = P[faces]
    if cut_half:
        keep = tri[:, :, 2].mean(1) >= -1e-9
        tri, owner = tri[keep], owner[keep]
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    n /= np.linalg.norm(n, axis=1, keepdims=True) + 1e-30
    light = np.array([0.4, -0.5, 0.77])
    shade = 0.35 + 0.65 * np.abs(n @ light)
    cmap = plt.get_cmap("tab10")
    colours = np.array([cmap(o % 10)[:3] for o in owner]) * shade[:, None]
    fig = plt.figure(figsize=(7, 6))
    ax = fig.add_subplot(projection="3d")
    ax.add_collection3d(Poly3DCollection(tri, facecolors=colours, edgecolors="none"))
    equal_axes(ax, P)
    ax.view_init(elev=25, azim=-60)
    ax.set_xlabel("x (axis) [mm]")
    ax.set_ylabel("y [mm]")
    ax.set_zlabel("z [mm]")
    ax.set_title(title)
    out = atomic_savefig(fig, path, dpi=110)
    plt.close(fig)
    return out
