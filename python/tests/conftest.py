# SPDX-License-Identifier: GPL-3.0-or-later
# Shared helpers of the Python module's tests: the CLI beside the module, and exact file I/O.
import csv
import os
import pathlib
import subprocess

import numpy as np
import pytest

SOURCE_DIR = pathlib.Path(os.environ.get("WORKSPAN_SOURCE_DIR", pathlib.Path(__file__).parents[2]))


def _exe():
    exe = os.environ.get("WORKSPAN_EXE")
    if exe:
        return pathlib.Path(exe)
    import workspan

    # build/python/workspan*.so -> build/bin/workspan
    return pathlib.Path(workspan.__file__).parents[1] / "bin" / "workspan"


@pytest.fixture(scope="session")
def cli():
    """Run `workspan ARGS...`; returns the CompletedProcess (check=True unless told)."""
    exe = _exe()
    assert exe.is_file(), f"the workspan executable is missing: {exe}"

    def run(*args, check=True):
        r = subprocess.run([str(exe), *map(str, args)], capture_output=True, text=True)
        if check and r.returncode != 0:
            raise AssertionError(f"workspan {' '.join(map(str, args))} failed: {r.stderr}")
        return r

    return run


def cli_error(result):
    """The message of a failed command: its `workspan: error: ...` line without the prefix."""
    assert result.returncode == 1, result.stderr
    line = result.stderr.strip().splitlines()[-1]
    assert line.startswith("workspan: error: "), line
    return line[len("workspan: error: "):]


def write_points_csv(path, P):
    """x,y,z CSV with every double in its shortest round-trip form (repr): read back exactly."""
    with open(path, "w") as f:
        f.write("x,y,z\n")
        for x, y, z in np.asarray(P, dtype=float):
            f.write(f"{x!r},{y!r},{z!r}\n")


def read_csv_columns(path):
    """A CSV as {column: float64 array}, parsed with Python's correctly rounded float()."""
    with open(path) as f:
        rows = [r for r in csv.reader(line for line in f if not line.startswith("#"))]
    header, body = rows[0], rows[1:]
    return {name: np.array([float(r[i]) for r in body]) for i, name in enumerate(header)}
