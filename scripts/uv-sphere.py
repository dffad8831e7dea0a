#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Write a UV sphere as a binary PLY mesh: a large, fine, convex object for --slave-boundary.

    scripts/uv-sphere.py NU NV RADIUS OUT.ply

NU points around each of the NV - 1 rings between the two poles, centred on the origin, faces
outward: 2 NU (NV - 1) triangles (NU = 2000, NV = 1000: 3,996,000 triangles, 100 MB), for
measuring what a finely tessellated object costs (docs/mapping.md, "--slave-boundary").
"""
import sys

import numpy as np


def main():
    if len(sys.argv) != 5:
        sys.exit(__doc__.strip().splitlines()[2].strip())
    nu, nv, radius, out = int(sys.argv[1]), int(sys.argv[2]), float(sys.argv[3]), sys.argv[4]
    if nu < 3 or nv < 2 or not radius > 0:
        sys.exit("uv-sphere.py: NU >= 3, NV >= 2 and RADIUS > 0")
    theta = np.linspace(0.0, np.pi, nv + 1)[1:-1]
    phi = np.linspace(0.0, 2.0 * np.pi, nu, endpoint=False)
    T, P = np.meshgrid(theta, phi, indexing="ij")
    rings = np.c_[(np.sin(T) * np.cos(P)).ravel(), (np.sin(T) * np.sin(P)).ravel(),
                  np.cos(T).ravel()]
    V = radius * np.vstack([[0.0, 0.0, 1.0], rings, [0.0, 0.0, -1.0]])
    j = np.arange(nu)

    def ring(i, k):
        return 1 + i * nu + (k % nu)

    F = [np.c_[np.zeros(nu, int), ring(0, j), ring(0, j + 1)]]
    for i in range(nv - 2):
        a, b, c, d = ring(i, j), ring(i, j + 1), ring(i + 1, j), ring(i + 1, j + 1)
        F += [np.c_[a, d, b], np.c_[a, c, d]]
    F.append(np.c_[np.full(nu, len(V) - 1), ring(nv - 2, j + 1), ring(nv - 2, j)])
    F = np.vstack(F)
    header = ("ply\nformat binary_little_endian 1.0\n"
              f"element vertex {len(V)}\nproperty double x\nproperty double y\nproperty double z\n"
              f"element face {len(F)}\nproperty list uchar int vertex_indices\nend_header\n")
    faces = np.zeros(len(F), dtype=[("n", "u1"), ("i", "<i4", 3)])
    faces["n"] = 3
    faces["i"] = F
    with open(out, "wb") as f:
        f.write(header.encode())
        f.write(V.astype("<f8").tobytes())
        f.write(faces.tobytes())
    print(f"{out}: {len(V)} vertices, {len(F)} triangles")


if __name__ == "__main__":
    main()
