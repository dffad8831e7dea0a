#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""What the Hausdorff distance of a radial hull map is made of, direction by direction. For
docs/mapping.md, "Measured: the tab_map table" (the rows that miss the Hausdorff target).

  workspan simulate --scenario shoulder --seed 3 -o m.csv
  workspan simulate --scenario sphere --seed 4 -o s.csv
  workspan map --master m.csv --slave s.csv -o map.json --export exp
  PYTHONPATH=build/python /usr/bin/python3 experiments/tab_map/hausdorff_parts.py map.json exp [m.csv]

Along a direction u of the frames (the radial model keeps directions, mapping/radial.h), the
master boundary's point at radius rho(u), a fraction t = rho / rho~ of the rounded master
radius rho~(u), lands at R(t) = T(u) P(t), T the target radius (1 - margin) rho~_s(u) between
the landmarks (where the Wendland correction is zero) and P the shell profile's R / T along
u (P(1) = 1, P'(1) = kappa, the end slope; P(t) = t when kappa = 1). So the image falls short
of the slave boundary's rho_s(u) by the relative amount

  log(rho_s / rho~_s) - log P(rho_m / rho~_m) - log(1 - margin),

split here into the slave hull's inward rounding (its log-sum-exp, hull_radius.h), the master
side (the gap -log t, the sum of the master planes' own excess over the master hull, the
thinned, pushed-out polytope the shell profile is given, exp/master_boundary.ply being the
hull, and their outward rounding, the Boltzmann average; and -log P(t), what the shell makes of
that gap on the image) and the margin, over 20,000 directions.
Each is printed as a relative radius and in millimetres (times the slave radius in that
direction), mean and largest, and at the direction where their sum is largest: how many master
planes come within 6 / beta of the maximum there and how far apart their normals are (a corner
of the master hull, where the average of many near planes falls farthest below their maximum).
Given the master recording (m.csv), also how fast the hand moves near that corner: the largest
step between consecutive samples within 3 % of the master planes' radius and 0.25 (chordal) of
the worst direction, against the median and the 99.9th percentile of the steps of all samples
within 3 % of it.
"""
import json
import sys

import numpy as np
import workspan


def fibonacci(n):
    i = np.arange(n) + 0.5
    phi = np.arccos(1.0 - 2.0 * i / n)
    theta = np.pi * (1.0 + 5.0**0.5) * i
    return np.stack([np.cos(theta) * np.sin(phi), np.sin(theta) * np.sin(phi), np.cos(phi)], 1)


def hull_planes(V, F, origin, scale):
    """a_f = n_f / d_f of each triangle in the frame q = (x - origin) / scale."""
    Q = (V - origin) / scale
    A, B, C = Q[F[:, 0]], Q[F[:, 1]], Q[F[:, 2]]
    n = np.cross(B - A, C - A)
    n /= np.linalg.norm(n, axis=1)[:, None]
    return n / (n * A).sum(axis=1)[:, None]


def main(mapping_path, export, recording=None):
    m = json.load(open(mapping_path))
    if m.get("model") != "radial" or "hulls" not in m:
        sys.exit(f"{mapping_path}: needs a radial map with hulls (the recommended preset)")
    h = m["hulls"]
    master_origin = np.array(m["master_frame"]["origin"])
    master_scale = np.array(m["master_frame"]["scale"])
    slave_scale = np.array(m["slave_frame"]["scale"])
    V, F = workspan.read_mesh(export + "/master_boundary.ply")
    hull = hull_planes(np.asarray(V), np.asarray(F), master_origin, master_scale)
    Pm = np.array(h["master_planes"])
    Ps = np.array(h["slave_planes"])
    bm, bs = h["master_sharpness"], h["sharpness"]
    U = fibonacci(20000)

    h_hull = (U @ hull.T).max(axis=1)
    dm = U @ Pm.T
    h_planes = dm.max(axis=1)
    w = np.exp(bm * (dm - h_planes[:, None]))
    h_master = (w * dm).sum(axis=1) / w.sum(axis=1)  # Boltzmann average, <= h_planes
    ds = U @ Ps.T
    h_slave_exact = ds.max(axis=1)
    h_slave = h_slave_exact + np.log(np.exp(bs * (ds - h_slave_exact[:, None])).sum(axis=1)) / bs

    # The shell profile along each direction (mapping/radial.h): R / T = (s0 t + D Psi(t) -
    # e E(t)) / tau with tau = T / rho~ and t the master boundary's fraction of rho~.
    kappa = h.get("shell_end_slope", 1.0)
    a, b = h["shell_start"], h["shell_peak"]
    h1, c = (1 - a) / (1 + b), 0.5 * (1 - b)
    beta, dip = (1 - kappa * c) / (1 - c), (1 - kappa) / (1 - kappa * c)
    s0 = m["core"]["scale"]
    tau = (1.0 - h["margin"]) * h_master / h_slave
    t = h_master / h_hull
    y = np.clip((t - b) / (1 - b), 0.0, 1.0)  # the master boundary lies past the ramp's peak
    Psi = 0.5 * (b - a) + (1 - b) * (y - (1 - h1) * y**3 * (1 - 0.5 * y))
    E = (1 - b) * y**3 * (1 - 0.5 * y)
    D = (beta * tau - s0) / h1
    P = (s0 * t + D * Psi - dip * (s0 + h1 * D) * E) / tau
    parts = {
        "master planes beyond the hull": np.log(h_hull / h_planes),
        "master rounding (outward)": np.log(h_planes / h_master),
        f"master side on the image (x{kappa:g})": -np.log(P),
        "slave rounding (inward)": np.log(h_slave / h_slave_exact),
        "margin": np.full(len(U), -np.log(1.0 - h["margin"])),
    }
    total = sum(v for k, v in parts.items() if not k.startswith("master ") or "image" in k)
    radius = np.linalg.norm(slave_scale * U / h_slave_exact[:, None], axis=1)  # metres
    worst = int(np.argmax(total * radius))
    print(f"{mapping_path}: the image's shortfall along 20000 directions")
    if np.any(t <= b):
        print(f"note: the master boundary lies inside the ramp's peak in {np.sum(t <= b)} directions")
    print(f"{'part':36s} {'mean':>8s} {'max':>8s} {'mean mm':>8s} {'max mm':>8s} {'at worst mm':>11s}")
    for name, f in list(parts.items()) + [("sum (the image, the slave side, the margin)", total)]:
        mm = f * radius * 1e3
        print(f"{name:36s} {f.mean():8.4f} {f.max():8.4f} {mm.mean():8.2f} {mm.max():8.2f}"
              f" {mm[worst]:11.2f}")
    u = U[worst]
    gap = bm * (dm[worst].max() - dm[worst])
    near = np.flatnonzero(gap < 6.0)
    normals = Pm[near] / np.linalg.norm(Pm[near], axis=1)[:, None]
    spread = np.degrees(np.arccos(np.clip(normals @ normals.T, -1.0, 1.0))).max()
    print(f"worst direction {np.round(u, 3)}: {len(near)} master planes within 6 / beta of the"
          f" maximum (beta {bm:g}), normals up to {spread:.0f} degrees apart")
    if recording:
        X = np.asarray(workspan.read_points(recording))
        Q = (X - master_origin) / master_scale
        r = np.linalg.norm(Q, axis=1)
        D = Q / r[:, None]
        t = r * (D @ Pm.T).max(axis=1)  # radius over the master planes' radius
        step = np.linalg.norm(np.diff(X, axis=0), axis=1)
        near = t[:-1] > 0.97
        corner = near & (np.linalg.norm(D[:-1] - u, axis=1) < 0.25)
        fastest = step[corner].max() * 1e3 if corner.any() else 0.0
        print(f"steps within 3 % of the master planes: median {np.median(step[near]) * 1e3:.3f} mm,"
              f" p99.9 {np.quantile(step[near], 0.999) * 1e3:.3f} mm; near the worst direction"
              f" ({corner.sum()} samples) up to {fastest:.3f} mm")
    try:
        q = json.load(open(export + "/report.json"))["check"]["quality"]
        print(f"measured (report.json): Hausdorff {q['hausdorff_m'] * 1e3:.1f} mm,"
              f" mean distance {q['mean_distance_m'] * 1e3:.2f} mm")
    except (OSError, KeyError):
        pass


if __name__ == "__main__":
    if len(sys.argv) not in (3, 4):
        sys.exit(__doc__)
    main(*sys.argv[1:])
