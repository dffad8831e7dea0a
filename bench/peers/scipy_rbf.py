#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""scipy peer of the spline benchmark (bench/spline): RBFInterpolator on the same landmarks.

Run with Debian's /usr/bin/python3 (python3-scipy). workspan_bench_spline writes the landmark
and query files and a job file, runs

    /usr/bin/python3 bench/peers/scipy_rbf.py JOB.json RESULT.json

and reads RESULT.json back. Every array file is raw little-endian float64, row-major, 3
columns. Each task fits scipy.interpolate.RBFInterpolator(source, target, kernel=K, degree=1)
(K = "thin_plate_spline", r^2 ln r, the same interpolant as workspan's paper kernel
r^2 ln r^2; or "linear", -r, the same interpolant as the biharmonic kernel r) and times
itself with time.perf_counter:
  fit:      the constructor, `repeats` times (median)
  eval:     one call on all `query` points, `repeats` times (median)
  latency:  `calls` calls on one point each, each timed (percentiles are taken by the bench)
Where a task names `out`, the interpolant's values at `query` are written there, so the bench
can check that scipy and workspan agree. The environment is left as it is (OPENBLAS_CORETYPE
included); the BLAS that numpy actually loaded is reported.
"""
import ctypes
import json
import statistics
import sys
import time

import numpy as np
from scipy.interpolate import RBFInterpolator
import scipy


def load(path):
    return np.fromfile(path, dtype="<f8").reshape(-1, 3)


def blas_info():
    """Name, version and core of the BLAS loaded into this process (what threadpoolctl reports)."""
    libs = set()
    try:
        with open("/proc/self/maps") as maps:
            for line in maps:
                path = line.split()[-1]
                if "blas" in path.rsplit("/", 1)[-1].lower() and path.endswith(tuple(".so" + s for s in ("", ".0", ".3"))):
                    libs.add(path)
    except OSError:
        pass
    info = {"libraries": sorted(libs)}
    for path in sorted(libs):
        try:
            lib = ctypes.CDLL(path)
        except OSError:
            continue
        if hasattr(lib, "openblas_get_config"):
            lib.openblas_get_config.restype = ctypes.c_char_p
            info["openblas_config"] = lib.openblas_get_config().decode()
            if hasattr(lib, "openblas_get_corename"):
                lib.openblas_get_corename.restype = ctypes.c_char_p
                info["openblas_core"] = lib.openblas_get_corename().decode()
            if hasattr(lib, "openblas_get_num_threads"):
                info["threads"] = lib.openblas_get_num_threads()
            break
    return info


def run_task(task):
    source, target = load(task["source"]), load(task["target"])
    kernel = task["kernel"]
    repeats = max(1, int(task.get("repeats", 1)))
    result = {"id": task["id"]}
    fit_times = []
    for _ in range(repeats if task["kind"] == "fit" else 1):
        t0 = time.perf_counter()
        interp = RBFInterpolator(source, target, kernel=kernel, degree=1)
        fit_times.append(time.perf_counter() - t0)
    result["fit_s"] = statistics.median(fit_times)
    if task["kind"] in ("fit", "eval") and task.get("query"):
        query = load(task["query"])
        eval_times = []
        for _ in range(repeats if task["kind"] == "eval" else 1):
            t0 = time.perf_counter()
            values = interp(query)
            eval_times.append(time.perf_counter() - t0)
        result["eval_s"] = statistics.median(eval_times)
        if task.get("out"):
            np.ascontiguousarray(values, dtype="<f8").tofile(task["out"])
    if task["kind"] == "latency":
        query = load(task["query"])
        calls = int(task["calls"])
        times = np.empty(calls)
        for k in range(calls):
            x = query[k % len(query)][None, :]
            t0 = time.perf_counter()
            interp(x)
            times[k] = time.perf_counter() - t0
        result["latency_s"] = times.tolist()
    return result


def main():
    if len(sys.argv) != 3:
        sys.exit("usage: scipy_rbf.py JOB.json RESULT.json")
    with open(sys.argv[1]) as f:
        job = json.load(f)
    results = [run_task(task) for task in job["tasks"]]
    out = {"scipy": scipy.__version__, "numpy": np.__version__, "blas": blas_info(),
           "results": results}
    with open(sys.argv[2], "w") as f:
        json.dump(out, f)


if __name__ == "__main__":
    main()
