#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""The radial hull map's smoothness against its boundary match: a numpy model of the hull
variant with its core profile (mapping/radial.h, mapping files of version 2) and of one
smoother alternative, on one `workspan map` result. This is the measurement that led to the
shell profile workspan now uses (version 3; tab_map measures it): the core profile's
Jacobian depends on the direction alone at every radius.

  workspan simulate --scenario shoulder --seed 1 -o m.csv
  workspan simulate --scenario pot --seed 2 -o s.csv
  workspan map --master m.csv --slave s.csv -o map.json
  /usr/bin/python3 experiments/tab_map/smoothness_frontier.py map.json m.csv

Rows:
  hull, beta B     the hull variant with the core profile as workspan evaluates a version-2
                   file (no landmark bumps: they change the smoothness by under 1 %), its
                   hulls rounded with sharpness B; s0 and the core radius as fit_radial sets
                   them for that profile, from the file's landmarks and planes;
  averaged, margin M  log s averaged over directions with a Wendland partition of unity (support
                   sigma radians, 4000 Fibonacci centres), and blended in from a smoother
                   interior; the slave radius shrunk by M.
Columns: smoothness p99.9 of |J(x_k+1) - J(x_k)| / |J(x_k)| along the recording (the Jacobian
by central differences), the fraction of mapped samples inside the slave hull, and the radial
error of g(master hull) against the slave hull over 20,000 directions (p99 and max, mm).
Slow (numpy, minutes); it measures the trade-off, it is not part of the toolkit.
"""
import json
import sys

import numpy as np


def fibonacci(n):
    i = np.arange(n) + 0.5
    z = 1 - 2 * i / n
    phi = np.pi * (1 + 5 ** 0.5) * i
    r = np.sqrt(1 - z * z)
    return np.c_[r * np.cos(phi), r * np.sin(phi), z]


def lse(P, u, beta):
    d = u @ P.T
    M = d.max(1, keepdims=True)
    return (M + np.log(np.exp(beta * (d - M)).sum(1, keepdims=True)) / beta)[:, 0]


def boltzmann(P, u, beta):
    d = u @ P.T
    M = d.max(1, keepdims=True)
    w = np.exp(beta * (d - M))
    return (w * d).sum(1) / w.sum(1)


class Frames:
    def __init__(self, m):
        self.om = np.array(m["master_frame"]["origin"])
        self.am = np.array(m["master_frame"]["scale"])
        self.os = np.array(m["slave_frame"]["origin"])
        self.as_ = np.array(m["slave_frame"]["scale"])
        self.Pm = np.array(m["hulls"]["master_planes"])
        self.Ps = np.array(m["hulls"]["slave_planes"])
        # s0 and eps as fit_radial sets them for the core profile: s0 the geometric mean of the
        # landmarks' stretches, eps a quarter of the nearest landmark or facet (master; slave
        # over s0). A version-3 file stores the shell profile's own s0, not this one.
        src = np.array(m["landmarks"]["source"])
        dst = np.array(m["landmarks"]["target"])
        rm = np.linalg.norm((src - self.om) / self.am, axis=1)
        rs = np.linalg.norm((dst - self.os) / self.as_, axis=1)
        self.s0 = float(np.exp(np.mean(np.log(rs / rm))))
        near_m = min(rm.min(), 1 / np.linalg.norm(self.Pm, axis=1).max())
        near_s = min(rs.min(), 1 / np.linalg.norm(self.Ps, axis=1).max())
        self.eps = 0.25 * min(near_m, near_s / self.s0)

    def polar(self, X):
        q = (X - self.om) / self.am
        r = np.linalg.norm(q, axis=1)
        return r, q / r[:, None]

    def out(self, R, u):
        return self.os + self.as_ * (R[:, None] * u)

    def jacobian(self, X, h=1e-7):
        J = np.zeros((len(X), 3, 3))
        for k in range(3):
            e = np.zeros(3)
            e[k] = h
            J[:, :, k] = (self(X + e) - self(X - e)) / (2 * h)
        return J.reshape(len(X), 9)


class Hull(Frames):
    """The hull variant of workspan's radial map, core profile (without the landmark bumps)."""

    def __init__(self, m, beta):
        super().__init__(m)
        self.beta = beta
        self.margin = 0.003  # RadialHulls::kCoreMargin

    def __call__(self, X):
        r, u = self.polar(X)
        hm = boltzmann(self.Pm, u, self.beta)
        hs = lse(self.Ps, u, self.beta)
        cm, cs = self.eps / 2, self.s0 * self.eps / 2
        s = np.exp(np.log((1 - cs * hs) / hs) - np.log((1 - cm * hm) / hm) + np.log1p(-self.margin))
        t = r / self.eps
        psi = np.where(t < 1, self.eps * t ** 3 * (1 - 0.5 * t), r - 0.5 * self.eps)
        return self.out(self.s0 * r + (s - self.s0) * psi, u)


class PartitionOfUnity:
    def __init__(self, centres, values, support):
        self.C, self.v, self.sigma = centres, values, support

    def __call__(self, u):
        out = np.empty(len(u))
        for i in range(0, len(u), 2000):
            d = np.linalg.norm(u[i:i + 2000, None, :] - self.C[None], axis=2)
            q = np.minimum(d / self.sigma, 1)
            w = (1 - q) ** 4 * (4 * q + 1)
            out[i:i + 2000] = (w * self.v).sum(1) / w.sum(1)
        return out


def Q(x):
    return x ** 3 - 0.5 * x ** 4


class Averaged(Frames):
    """R = rho(u) [s0 Psi0(t) + S(u) Psi1(t) + s(u) Psi2(t)], t = r / rho(u): a linear core, a
    widely smoothed stretch S inside, the narrowly smoothed s that meets the boundary outside;
    every weight >= 0 and summing to 1, so dR/dr > 0 (no fold)."""

    def __init__(self, m, margin, sigma=0.08, core=0.15, a=0.5, b=0.9):
        super().__init__(m)
        self.e, self.a, self.b = core, a, b
        rm = lambda u: 1 / np.max(u @ self.Pm.T, axis=1)
        rs = lambda u: 1 / np.max(u @ self.Ps.T, axis=1)
        wide = fibonacci(300)
        self.rho = PartitionOfUnity(wide, np.log(rm(wide)), 0.6)
        self.S = PartitionOfUnity(wide, np.log(rs(wide) / rm(wide)), 0.6)
        C = fibonacci(4000)
        rho = np.exp(self.rho(C))
        P0, P1, P2 = self.psis(rm(C) / rho)
        need = (rs(C) * (1 - margin) / rho - self.s0 * P0 - np.exp(self.S(C)) * P1) / P2
        self.s = PartitionOfUnity(C, np.log(need), sigma)

    def psis(self, t):
        e, a, b = self.e, self.a, self.b
        P0 = np.where(t < e, t - e * Q(np.minimum(t / e, 1)), e / 2)
        x = np.clip((t - a) / (b - a), 0, 1)
        P2 = np.where(t < a, 0, np.where(t < b, (b - a) * Q(x), (b - a) / 2 + (t - b)))
        return P0, t - P0 - P2, P2

    def __call__(self, X):
        r, u = self.polar(X)
        rho = np.exp(self.rho(u))
        P0, P1, P2 = self.psis(r / rho)
        return self.out(rho * (self.s0 * P0 + np.exp(self.S(u)) * P1 + np.exp(self.s(u)) * P2), u)


def measure(g, X):
    J = g.jacobian(X)
    change = np.linalg.norm(J[1:] - J[:-1], axis=1) / np.linalg.norm(J[:-1], axis=1)
    qs = (g(X) - g.os) / g.as_
    inside = np.mean(np.max(qs @ g.Ps.T, axis=1) <= 1)
    U = fibonacci(20000)
    Xb = g.om + g.am * ((1 / np.max(U @ g.Pm.T, axis=1))[:, None] * U)
    qb = (g(Xb) - g.os) / g.as_
    rb = np.linalg.norm(qb, axis=1)
    ub = qb / rb[:, None]
    err = 1000 * np.abs(rb - 1 / np.max(ub @ g.Ps.T, axis=1)) * np.linalg.norm(ub * g.as_, axis=1)
    return np.quantile(change, 0.999), inside, np.quantile(err, 0.99), err.max()


def main():
    m = json.load(open(sys.argv[1]))
    X = np.genfromtxt(sys.argv[2], delimiter=",", names=True)
    X = np.c_[X["x"], X["y"], X["z"]]
    print("| variant | smoothness p99.9 | inside | boundary error p99 / max (mm) |")
    print("|---|---|---|---|")
    rows = [(f"hull, beta {b:g}", lambda b=b: Hull(m, b)) for b in (400, 100, 30)]
    rows += [(f"averaged, margin {k:g} %", lambda k=k: Averaged(m, k / 100)) for k in (0, 1, 2)]
    for label, make in rows:
        s, inside, p99, worst = measure(make(), X)
        print(f"| {label} | {s:.3f} | {100 * inside:.1f} % | {p99:.2f} / {worst:.2f} |", flush=True)


if __name__ == "__main__":
    main()
