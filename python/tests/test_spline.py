# SPDX-License-Identifier: GPL-3.0-or-later
# workspan.Spline and workspan.Map against `workspan tps fit` / `workspan apply` and scipy.
import json
import threading
import time

import numpy as np
import pytest
from scipy.interpolate import RBFInterpolator

import workspan
from conftest import cli_error, read_csv_columns, write_points_csv


def landmarks(n=40, seed=7):
    rng = np.random.default_rng(seed)
    S = rng.uniform(-0.1, 0.1, (n, 3)) + [0.3, -0.2, 0.5]
    T = 1.4 * S + 0.02 * np.sin(25 * S[:, [1, 2, 0]]) + [0.05, 0.0, -0.1]
    return S, T


@pytest.mark.parametrize(
    "kernel,lam,support",
    [("paper", 0.0, None), ("biharmonic", 0.0, None), ("paper", 1e-4, None),
     ("wendland", 0.0, 0.12)],
)
def test_fit_file_is_the_clis_byte_for_byte(tmp_path, cli, kernel, lam, support):
    S, T = landmarks()
    write_points_csv(tmp_path / "s.csv", S)
    write_points_csv(tmp_path / "t.csv", T)
    args = ["tps", "fit", "--source", tmp_path / "s.csv", "--target", tmp_path / "t.csv",
            "--kernel", kernel, "--lambda", repr(lam), "-o", tmp_path / "cli.json"]
    if support is not None:
        args += ["--support", repr(support)]
    cli(*args)
    g = workspan.Spline.fit(S, T, kernel=kernel, lam=lam, support=support)
    g.save(str(tmp_path / "py.json"))
    assert (tmp_path / "py.json").read_bytes() == (tmp_path / "cli.json").read_bytes()
    assert g.kernel == kernel and g.lam == lam

    # Evaluation and Jacobian: the doubles `workspan apply --jacobian` writes.
    P = np.random.default_rng(3).uniform(0.15, 0.45, (500, 3)) - [0.0, 0.5, -0.2]
    write_points_csv(tmp_path / "p.csv", P)
    cli("apply", tmp_path / "cli.json", "--in", tmp_path / "p.csv", "-o", tmp_path / "q.csv",
        "--jacobian")
    q = read_csv_columns(tmp_path / "q.csv")
    Y = np.column_stack([q["x"], q["y"], q["z"]])
    J = np.column_stack([q[f"j{r}{c}"] for r in (1, 2, 3) for c in (1, 2, 3)])
    assert np.array_equal(g(P), Y)
    assert np.array_equal(g.jacobian(P).reshape(-1, 9), J)
    loaded = workspan.Spline.load(str(tmp_path / "cli.json"))
    assert np.array_equal(loaded(P), Y)
    assert np.array_equal(workspan.Map.load(str(tmp_path / "cli.json"))(P), Y)


def test_fit_report_is_what_tps_fit_prints(tmp_path, cli):
    S, T = landmarks()
    write_points_csv(tmp_path / "s.csv", S)
    write_points_csv(tmp_path / "t.csv", T)
    out = cli("tps", "fit", "--source", tmp_path / "s.csv", "--target", tmp_path / "t.csv",
              "--kernel", "paper", "-o", tmp_path / "m.json").stdout
    g = workspan.Spline.fit(S, T, kernel="paper")
    r = g.report
    assert r["pairs"] == 40 and r["centres"] == 40 and r["kernel"] == "paper"
    assert f"max landmark residual {r['max_residual']:.3g} m" in out
    assert f"bending energy {r['bending_energy']:.6g}" in out
    assert f"condition estimate {r['condition']:.3g}" in out
    assert r["max_residual"] < 1e-12 and r["bending_energy"] > 0 and not r["affine"]
    assert np.abs(g.residuals).max() == pytest.approx(0, abs=1e-12)
    # An affine target: the spline is affine (the paper's proof), with no bending energy.
    A = np.array([[1.1, 0.2, 0.0], [-0.1, 0.9, 0.3], [0.0, 0.1, 1.2]])
    h = workspan.Spline.fit(S, S @ A.T + 0.5, kernel="paper")
    assert h.is_affine() and h.report["affine"]
    assert h.bending_energy == pytest.approx(0, abs=1e-12)


def test_fit_precision_auto_refines_a_float_factor_where_tps_fit_does():
    S, T = landmarks(n=1200, seed=8)
    g = workspan.Spline.fit(S, T, kernel="paper")
    h = workspan.Spline.fit(S, T, kernel="paper", precision="double")
    assert g.refinement_steps > 0 and g.report["refinement_steps"] == g.refinement_steps
    assert h.refinement_steps == 0
    P = np.random.default_rng(4).uniform(0.2, 0.4, (200, 3))
    assert np.abs(g(P) - h(P)).max() <= 1e-9 * np.abs(h(P)).max()
    assert np.abs(g.residuals).max() <= 1e-12
    small = workspan.Spline.fit(*landmarks(), kernel="paper")
    assert small.refinement_steps == 0
    with pytest.raises(workspan.InputError, match="precision 'half'"):
        workspan.Spline.fit(S, T, precision="half")


@pytest.mark.parametrize("kernel,scipy_kernel", [("paper", "thin_plate_spline"),
                                                 ("biharmonic", "linear")])
def test_fit_matches_scipy_rbf_interpolator(kernel, scipy_kernel):
    # paper: r^2 ln r^2 = 2 r^2 ln r, scipy's thin_plate_spline up to the factor 2 (which the
    # weights absorb); biharmonic: r, scipy's linear (-r) up to the sign. Both with the affine
    # part (degree 1), so the interpolants are the same function.
    S, T = landmarks(60)
    g = workspan.Spline.fit(S, T, kernel=kernel)
    ref = RBFInterpolator(S, T, kernel=scipy_kernel, degree=1)
    P = np.random.default_rng(11).uniform(0.15, 0.45, (2000, 3)) - [0.0, 0.5, -0.2]
    assert np.abs(g(P) - ref(P)).max() < 1e-9
    assert np.abs(g(S) - T).max() < 1e-12


def test_smoothing_matches_scipy():
    # (K + lam I) w with K = r^2 ln r^2 = 2 K_scipy: scipy's smoothing is lam / 2.
    S, T = landmarks(60)
    lam = 1e-5
    g = workspan.Spline.fit(S, T, kernel="paper", lam=lam)
    ref = RBFInterpolator(S, T, kernel="thin_plate_spline", degree=1, smoothing=lam / 2)
    P = np.random.default_rng(12).uniform(0.2, 0.4, (500, 3)) - [0.0, 0.5, -0.2]
    assert np.abs(g(P) - ref(P)).max() < 1e-9
    assert g.max_residual > 1e-6  # smoothing: no longer interpolating


def test_jacobian_is_the_derivative():
    S, T = landmarks()
    g = workspan.Spline.fit(S, T, kernel="biharmonic")
    x = np.array([0.31, -0.18, 0.52])
    h = 1e-6
    numeric = np.column_stack([(g(x + h * e) - g(x - h * e)) / (2 * h) for e in np.eye(3)])
    assert g.jacobian(x).shape == (3, 3)
    assert np.abs(g.jacobian(x) - numeric).max() < 1e-6


def test_invert_recovers_the_master_points():
    S, T = landmarks()
    g = workspan.Spline.fit(S, T, kernel="biharmonic")
    X = np.random.default_rng(5).uniform(-0.05, 0.05, (200, 3)) + [0.3, -0.2, 0.5]
    inv = g.invert(g(X))
    assert inv.converged.all() and set(inv.status) == {"converged"}
    assert np.abs(inv.x - X).max() < 1e-9
    assert (inv.residual <= 1e-12).all() and (inv.determinant > 0).all()
    path = g.invert(g(X[:20]), start=X[0], path=True)
    assert path.converged.all() and np.abs(path.x - X[:20]).max() < 1e-9
    with pytest.raises(ValueError, match="tolerance"):
        g.invert(T, tolerance=0.0)


def test_fortran_order_and_lists_give_the_same_bits():
    S, T = landmarks()
    g = workspan.Spline.fit(S, T)
    h = workspan.Spline.fit(np.asfortranarray(S), T.tolist())
    P = np.random.default_rng(1).uniform(0.2, 0.4, (300, 3))
    assert np.array_equal(g(P), h(P))
    assert np.array_equal(g(P), g(np.asfortranarray(P)))
    assert np.array_equal(g.jacobian(P), g.jacobian(np.asfortranarray(P)))
    assert g(P).flags.c_contiguous and g(P).dtype == np.float64
    # Views are read in place, whatever their strides.
    for view in (P[::3], P[::-1], np.asfortranarray(P)[5:40], (np.zeros((300, 7)) + 0.3)[:, 2:5]):
        assert np.array_equal(g(view), g(np.ascontiguousarray(view)))
        assert np.array_equal(g.jacobian(view), g.jacobian(np.ascontiguousarray(view)))
    assert np.array_equal(g(P[7]), g(P[7:8])[0]) and g(P[7]).shape == (3,)
    assert np.array_equal(g(P[:, 0:3][4]), g(P)[4])
    h = workspan.Spline.fit(S[::-1], T[::-1])
    assert np.array_equal(h.source, S[::-1])


def bad_inputs():
    S, T = landmarks()
    nan = S.copy()
    nan[4, 1] = np.nan
    return [
        (S[:, :2], T, r"'source' must have shape \(n, 3\).*\(40, 2\)"),
        (S.astype(np.int64), T, r"'source' must have dtype float64; got int64"),
        (S.astype(np.float32), T, r"'source' must have dtype float64; got float32"),
        (nan, T, r"'source' row 4 is not finite"),
        (np.zeros((0, 3)), np.zeros((0, 3)), r"landmark pairs"),
        (S, T[:-1], r"40.*39|39.*40"),
        ("points", T, r"numpy array"),
    ]


@pytest.mark.parametrize("source,target,message", bad_inputs())
def test_bad_input_raises_value_error(source, target, message):
    with pytest.raises(ValueError, match=message):
        workspan.Spline.fit(source, target)


def test_bad_points_to_evaluate():
    g = workspan.Spline.fit(*landmarks())
    for bad, message in [(np.zeros((5, 2)), "shape"), (np.zeros((5, 3), dtype=int), "dtype"),
                         (np.full((2, 3), np.inf), "row 0 is not finite"),
                         (np.ndarray((4, 3), float, bytes(200), strides=(25, 8)), "whole doubles"),
                         (np.ndarray((4, 3), float, bytes(200), offset=1), "aligned")]:
        with pytest.raises(workspan.InputError, match=message):
            g(bad)
        with pytest.raises(ValueError, match=message):
            g.jacobian(bad)
    assert g(np.zeros((0, 3))).shape == (0, 3)


def test_library_errors_have_the_clis_message(tmp_path, cli):
    S, T = landmarks()
    S[:, 2] = 0.5  # coplanar sources
    write_points_csv(tmp_path / "s.csv", S)
    write_points_csv(tmp_path / "t.csv", T)
    r = cli("tps", "fit", "--source", tmp_path / "s.csv", "--target", tmp_path / "t.csv",
            "-o", tmp_path / "m.json", check=False)
    with pytest.raises(workspan.InputError) as e:
        workspan.Spline.fit(S, T, kernel="paper")
    # the command line names the two files the pairs came from, then the library's message
    files = f"the landmark pairs of '{tmp_path / 's.csv'}' and '{tmp_path / 't.csv'}': "
    assert files + str(e.value) == cli_error(r)
    assert not (tmp_path / "m.json").exists()
    with pytest.raises(workspan.InputError, match="unknown kernel 'cubic'"):
        workspan.Spline.fit(*landmarks(), kernel="cubic")


def test_newer_mapping_file_is_refused_as_the_cli_does(tmp_path, cli):
    S, T = landmarks()
    g = workspan.Spline.fit(S, T)
    g.save(str(tmp_path / "m.json"))
    j = json.loads((tmp_path / "m.json").read_text())
    j["version"] = 3
    (tmp_path / "new.json").write_text(json.dumps(j))
    write_points_csv(tmp_path / "p.csv", S)
    r = cli("apply", tmp_path / "new.json", "--in", tmp_path / "p.csv", "-o", tmp_path / "q.csv",
            check=False)
    for load in (workspan.Map.load, workspan.Spline.load):
        with pytest.raises(workspan.InputError) as e:
            load(str(tmp_path / "new.json"))
        assert str(e.value) == cli_error(r)
    (tmp_path / "cut.json").write_text((tmp_path / "m.json").read_text()[:200])
    with pytest.raises(ValueError, match="cut.json"):
        workspan.Map.load(str(tmp_path / "cut.json"))


def test_save_to_a_missing_folder_leaves_nothing(tmp_path):
    g = workspan.Spline.fit(*landmarks())
    with pytest.raises(ValueError):
        g.save(str(tmp_path / "no" / "m.json"))
    assert list(tmp_path.iterdir()) == []


MEMORY_PROBE = r"""
import resource, sys
import numpy as np
import workspan
rng = np.random.default_rng(2)
S = rng.uniform(-1, 1, (8, 3)); T = S * 1.5 + 0.1 * S ** 2
g = workspan.Spline.fit(S, T)
n = 4_000_000  # 96 MB of float64 points
# Fortran order as the transpose of a (3, n) array: no transient copy raises the peak first.
X = rng.uniform(-1, 1, (n, 3)) if sys.argv[1] == "C" else rng.uniform(-1, 1, (3, n)).T
assert X.flags.c_contiguous if sys.argv[1] == "C" else X.flags.f_contiguous
del rng
before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
Y = g(X)
after = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
print((after - before) * 1024 / X.nbytes)
"""


@pytest.mark.parametrize("order", ["C", "F"])
def test_contiguous_input_is_not_copied(order):
    # The peak memory of g(X) grows by the output (one X's worth) and nothing for the input:
    # a copy of X would add a second X's worth.
    import subprocess
    import sys

    r = subprocess.run([sys.executable, "-c", MEMORY_PROBE, order], capture_output=True,
                       text=True, check=True)
    growth = float(r.stdout)
    assert growth < 1.4, f"g(X) grew the peak memory by {growth:.2f} x the input"


def test_long_calls_release_the_gil():
    rng = np.random.default_rng(4)
    S = rng.uniform(-1, 1, (400, 3))
    g = workspan.Spline.fit(S, np.sin(S))
    # A call long enough to see the loop below run beside it: at least 0.2 s alone, on a quiet
    # machine as on a loaded one (a fixed size took under 0.05 s on a quiet one).
    rows = 400_000
    while True:
        X = rng.uniform(-1, 1, (rows, 3))
        t0 = time.perf_counter()
        g(X)
        alone = time.perf_counter() - t0
        if alone >= 0.2 or rows >= 6_400_000:
            break
        rows *= 2

    done = threading.Event()
    worker = threading.Thread(target=lambda: (g(X), done.set()))
    ticks, last, gap = 0, time.perf_counter(), 0.0
    worker.start()
    start = time.perf_counter()
    while not done.is_set():
        now = time.perf_counter()
        gap = max(gap, now - last)
        last = now
        ticks += 1
    worker.join()
    during = time.perf_counter() - start
    # Python kept running while the call ran: many iterations and no pause of the call's
    # length (with the GIL held, the loop would stop for the whole call).
    assert during > 0.05 and ticks > 1000
    assert gap < 0.5 * max(during, alone), (gap, during, alone)
