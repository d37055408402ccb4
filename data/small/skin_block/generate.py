#!/usr/bin/env python3
"""Writes the skin block of the paper's Figure 2: a 60 x 60 x 4.5 mm block of soft tissue (skin.ply,
level 0) with one sausage-shaped muscle inside it (muscle.ply, level 1), the block's outer skin
surface, its top face alone (skin_top.ply, an open square the layers' depths are measured from and
the visual surface the simulation moves, in 0.5 mm squares), and the skull the block slides over
(skull.ply, a closed slab whose top face lies 0.2 mm under the block), in mm.

ASCII PLY rather than OBJ: assimp's OBJ reader zeroes a 16 MB stream buffer for every file, which
costs more than voxelising the whole block.

The files in this folder were made by running this script; it is deterministic:
    python3 data/small/skin_block/generate.py data/small/skin_block
"""
import math
import sys
from pathlib import Path


def write_ply(path, vertices, triangles, comment):
    with open(path, "w") as out:
        out.write("ply\nformat ascii 1.0\n")
        out.write(f"comment {comment}\ncomment made by generate.py; units mm\n")
        out.write(f"element vertex {len(vertices)}\nproperty double x\nproperty double y\nproperty double z\n")
        out.write(f"element face {len(triangles)}\nproperty list uchar int vertex_indices\nend_header\n")
        for v in vertices:
            out.write("%.9g %.9g %.9g\n" % v)
        for t in triangles:
            out.write("3 %d %d %d\n" % t)


def box(low, high):
    vertices = [(high[0] if c & 1 else low[0], high[1] if c & 2 else low[1], high[2] if c & 4 else low[2])
                for c in range(8)]
    quads = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
    triangles = []
    for q in quads:
        triangles += [(q[0], q[1], q[2]), (q[0], q[2], q[3])]
    return vertices, triangles


def square(low, high, z, cells):
    """An open square at height z, facing +z (out of the block), in cells x cells squares, each split
    along its low-high diagonal."""
    vertices = [(low[0] + (high[0] - low[0]) * i / cells, low[1] + (high[1] - low[1]) * j / cells, z)
                for j in range(cells + 1) for i in range(cells + 1)]
    vertex = lambda i, j: j * (cells + 1) + i
    triangles = []
    for j in range(cells):
        for i in range(cells):
            triangles += [(vertex(i, j), vertex(i + 1, j), vertex(i + 1, j + 1)),
                          (vertex(i, j), vertex(i + 1, j + 1), vertex(i, j + 1))]
    return vertices, triangles


def capsule(start_x, end_x, y, z, radius, around=32, cap_rings=8, body_rings=40):
    """A cylinder along x with hemispherical caps, outward-facing."""
    rings = []  # (x, ring radius)
    for r in range(1, cap_rings + 1):  # start cap, from the pole towards the equator
        angle = math.pi / 2 * r / cap_rings
        rings.append((start_x + radius * (1 - math.cos(angle)), radius * math.sin(angle)))
    for r in range(1, body_rings):
        rings.append((start_x + radius + (end_x - start_x - 2 * radius) * r / body_rings, radius))
    for r in range(cap_rings, 0, -1):
        angle = math.pi / 2 * r / cap_rings
        rings.append((end_x - radius * (1 - math.cos(angle)), radius * math.sin(angle)))
    vertices = [(start_x, y, z)]
    for x, ring_radius in rings:
        for a in range(around):
            phi = 2 * math.pi * a / around
            vertices.append((x, y + ring_radius * math.cos(phi), z + ring_radius * math.sin(phi)))
    vertices.append((end_x, y, z))
    last = len(vertices) - 1
    triangles = []
    ring = lambda r, a: 1 + r * around + a % around
    for a in range(around):  # the start pole looks towards -x
        triangles.append((0, ring(0, a + 1), ring(0, a)))
    for r in range(len(rings) - 1):
        for a in range(around):
            triangles.append((ring(r, a), ring(r, a + 1), ring(r + 1, a + 1)))
            triangles.append((ring(r, a), ring(r + 1, a + 1), ring(r + 1, a)))
    for a in range(around):
        triangles.append((last, ring(len(rings) - 1, a), ring(len(rings) - 1, a + 1)))
    return vertices, triangles


def main():
    folder = Path(sys.argv[1] if len(sys.argv) > 1 else Path(__file__).parent)
    write_ply(folder / "skin.ply", *box((0, 0, 0), (60, 60, 4.5)), "skin block, 60 x 60 x 4.5 mm")
    write_ply(folder / "skin_top.ply", *square((0, 0), (60, 60), 4.5, 120), "outer skin surface: the block's top face")
    write_ply(folder / "skull.ply", *box((-10, -10, -5.2), (70, 70, -0.2)), "skull: a slab 0.2 mm under the block")
    # The muscle lies in the hypodermis: axis 1.5 mm above the block's base, radius 1 mm, 40 mm long.
    write_ply(folder / "muscle.ply", *capsule(10.0, 50.0, 30.0, 1.5, 1.0), "muscle, capsule of radius 1 mm")


if __name__ == "__main__":
    main()
