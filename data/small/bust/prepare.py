#!/usr/bin/env python3
"""Rebuilds data/small/bust/bust.obj from the Demosthenes bust of odedstein/meshes (README.md).

  data/small/bust/prepare.py [demosthenes-low-res.obj]

Scales the source (arbitrary units, +y up) by 200 mm per unit and moves it so that its lowest point
lies on y = 0 and its bounds are centred on x = z = 0. The mesh is kept as it is, open at its base.
Deterministic: a second run writes the same bytes.
"""
import os
import sys

SCALE = 200.0  # mm per unit: the bust 538 mm tall, about life size

here = os.path.dirname(os.path.abspath(__file__))
source = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "..", "..", "..", "..", "shared", "data", "real",
                                                             "demosthenes-low-res.obj")
vertices, faces = [], []
with open(source) as obj:
    for line in obj:
        fields = line.split()
        if not fields:
            continue
        if fields[0] == "v":
            vertices.append([float(c) * SCALE for c in fields[1:4]])
        elif fields[0] == "f":
            faces.append([int(c.split("/")[0]) for c in fields[1:]])
low = [min(v[a] for v in vertices) for a in range(3)]
high = [max(v[a] for v in vertices) for a in range(3)]
shift = [-(low[0] + high[0]) / 2, -low[1], -(low[2] + high[2]) / 2]
with open(os.path.join(here, "bust.obj"), "w") as out:
    out.write("# Demosthenes bust (ryanfb, CC BY 4.0) via odedstein/meshes, scaled to mm by data/small/bust/prepare.py\n")
    for v in vertices:
        out.write("v {:.4f} {:.4f} {:.4f}\n".format(*(v[a] + shift[a] for a in range(3))))
    for f in faces:
        out.write("f " + " ".join(str(i) for i in f) + "\n")
print("bust.obj: {} vertices, {} faces, {:.1f} x {:.1f} x {:.1f} mm".format(
    len(vertices), len(faces), *(high[a] - low[a] for a in range(3))))
