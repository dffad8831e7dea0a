#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Where a radial hull map is rough: its smoothness along recordings of the master arm, and
where the roughest steps lie. For tab_map's *held-out smoothness* column (docs/mapping.md,
"Measured: the tab_map table"): the same map along the recording it was made from and along
another recording of the same arm.

  workspan simulate --scenario shoulder --seed 1 -o m.csv
  workspan simulate --scenario shoulder --seed 101 -o held.csv
  workspan simulate --scenario pot --seed 2 -o s.csv
  workspan map --master m.csv --slave s.csv -o map.json
  PYTHONPATH=build/python /usr/bin/python3 experiments/tab_map/held_out_steps.py map.json m.csv held.csv

Per recording: the smoothness p99.9 of |J(x_k+1) - J(x_k)|_F / |J(x_k)|_F (steps longer than
10 times the 90th percentile of the step lengths skipped, as `workspan map`'s check does: the
same number as tab_map's columns), then for the steps at or above it (the largest 0.1 %):
where they lie, as t = |q| / rho(u), the radius over the master polytope's radius in that
direction (q in the master frame of the mapping file, rho from its master planes, unrounded),
whether moving along the direction alone (r from x_k to x_k+1 at x_k's direction) or
turning the direction alone changes J more, and the median change over those steps of the
tangential gradient of log h for each rounded hull (h = 1 / radius: the master hull's Boltzmann
average at its sharpness, the slave hull's log-sum-exp at its own, as mapping/hull_radius.h
defines them, here over every plane): which rounding turns there. The map must be the radial
model's hull variant.
"""
import json
import sys

import numpy as np
import workspan


def rough_steps(g, X):
    J = g.jacobian(X).reshape(len(X), 9)
    step = np.linalg.norm(np.diff(X, axis=0), axis=1)
    # nearest rank, as workspan's quantiles (common/quantile.h)
    keep = step <= 10.0 * np.quantile(step, 0.90, method="inverted_cdf")
    change = np.linalg.norm(np.diff(J, axis=0), axis=1) / np.linalg.norm(J[:-1], axis=1)
    p999 = np.quantile(change[keep], 0.999, method="inverted_cdf")
    worst = np.flatnonzero(keep & (change >= p999))
    return p999, worst, J


def log_gradient(planes, beta, U, outer):
    """Tangential gradient of log h at each row of U (unit directions), h as hull_radius.h."""
    d = U @ planes.T                          # a_f . u
    M = d.max(axis=1, keepdims=True)
    w = np.exp(beta * (d - M))
    p = w / w.sum(axis=1, keepdims=True)
    mean_a = p @ planes
    if outer:  # h = sum p (a . u); its gradient mean_a + beta (sum p e a - mean_e mean_a)
        e = d - M
        mean_e = (p * e).sum(axis=1, keepdims=True)
        h = M[:, 0] + mean_e[:, 0]
        grad = mean_a + beta * ((p * e) @ planes - mean_e * mean_a)
    else:      # h = M + log(sum w) / beta; its gradient mean_a
        h = M[:, 0] + np.log(w.sum(axis=1)) / beta
        grad = mean_a
    g = grad / h[:, None]
    return g - (g * U).sum(axis=1, keepdims=True) * U


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    path = sys.argv[1]
    file = json.load(open(path))
    if "hulls" not in file:
        sys.exit(path + ": not a radial map of the hull variant (no \"hulls\")")
    origin = np.array(file["master_frame"]["origin"])
    scale = np.array(file["master_frame"]["scale"])
    hulls = file["hulls"]
    planes = np.array(hulls["master_planes"])  # rows a_f: a_f . q = 1 on facet f
    slave_planes = np.array(hulls["slave_planes"])
    beta_m = hulls.get("master_sharpness", hulls["sharpness"])
    beta_s = hulls["sharpness"]
    g = workspan.Map.load(path)
    print("%-24s %8s %6s  %-34s %-17s %s" % ("recording", "p99.9", "steps",
                                             "t of those steps: 0.1-wide bins",
                                             "turning / moving", "log h change master / slave"))
    for recording in sys.argv[2:]:
        X = workspan.read_points(recording)
        p999, worst, J = rough_steps(g, X)
        q0 = (X[worst] - origin) / scale
        q1 = (X[worst + 1] - origin) / scale
        r0, r1 = np.linalg.norm(q0, axis=1), np.linalg.norm(q1, axis=1)
        u0, u1 = q0 / r0[:, None], q1 / r1[:, None]
        t = r0 * (u0 @ planes.T).max(axis=1)
        bins = np.bincount(np.minimum((t * 10).astype(int), 11), minlength=12)
        J0 = J[worst]
        moving = g.jacobian(origin + (r1[:, None] * u0) * scale).reshape(-1, 9)
        turning = g.jacobian(origin + (r0[:, None] * u1) * scale).reshape(-1, 9)
        by_turn = (np.linalg.norm(turning - J0, axis=1) > np.linalg.norm(moving - J0, axis=1)).sum()
        dm = np.linalg.norm(log_gradient(planes, beta_m, u1, True) -
                            log_gradient(planes, beta_m, u0, True), axis=1)
        ds = np.linalg.norm(log_gradient(slave_planes, beta_s, u1, False) -
                            log_gradient(slave_planes, beta_s, u0, False), axis=1)
        print("%-24s %8.4f %6d  %-34s %-17s %.3g / %.3g" % (
            recording, p999, len(worst), " ".join(str(b) for b in bins),
            "%d / %d" % (by_turn, len(worst) - by_turn), np.median(dm), np.median(ds)))


if __name__ == "__main__":
    main()
