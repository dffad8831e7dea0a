# SPDX-License-Identifier: GPL-3.0-or-later
# `cmake --install` puts an importable module under the prefix.
import os
import pathlib
import subprocess
import sys

import pytest

import workspan


def test_cmake_install_gives_an_importable_module(tmp_path):
    build = os.environ.get("WORKSPAN_BINARY_DIR")
    if not build:
        pytest.skip("run through ctest (WORKSPAN_BINARY_DIR names the build)")
    cmake = os.environ.get("WORKSPAN_CMAKE", "cmake")
    subprocess.run([cmake, "--install", build, "--prefix", str(tmp_path)], check=True,
                   capture_output=True)
    site = tmp_path / os.environ["WORKSPAN_PYTHON_INSTALL_DIR"]
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = str(site)
    code = ("import numpy as np, workspan\n"
            "S = np.random.default_rng(1).random((10, 3))\n"
            "g = workspan.Spline.fit(S, 2 * S)\n"
            "assert abs(g(S) - 2 * S).max() < 1e-12\n"
            "print(workspan.__file__, workspan.__version__)\n")
    r = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                       check=True, cwd=tmp_path)
    installed, version = r.stdout.split()
    assert pathlib.Path(installed).resolve().is_relative_to(site.resolve())
    assert version == workspan.__version__
