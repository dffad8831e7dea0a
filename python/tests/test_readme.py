# SPDX-License-Identifier: GPL-3.0-or-later
# The example of docs/python.md ("From Python") runs as written; every public name has a docstring.
# The file keeps its old name so that pytest collects it after test_pipeline.py: run before it
# (as test_docs.py), it changed the heap that test_boundary_is_the_clis[master-alpha-shape]
# meets, whose alpha shape's vertex order, and so the last bits of its volume, follow heap
# addresses; under ctest that test then failed every time.
import inspect
import re

import workspan
from conftest import SOURCE_DIR


def test_docs_python_example_runs(tmp_path, monkeypatch):
    text = (SOURCE_DIR / "docs" / "python.md").read_text()
    section = text.split("<!-- section:python -->")[1].split("<!-- /section:python -->")[0]
    blocks = re.findall(r"```python\n(.*?)```", section, re.S)
    assert len(blocks) == 1
    monkeypatch.chdir(tmp_path)
    exec(compile(blocks[0], "docs/python.md", "exec"), {})
    assert (tmp_path / "map.json").is_file() and (tmp_path / "tps.json").is_file()


def test_every_public_name_is_documented():
    names = [n for n in dir(workspan) if not n.startswith("_")]
    assert {"Spline", "Map", "map", "simulate", "boundary", "landmarks", "filter", "volume",
            "inside", "hausdorff"} <= set(names)
    for name in names:
        obj = getattr(workspan, name)
        assert obj.__doc__ and len(obj.__doc__.strip()) > 20, name
        if inspect.isclass(obj) and name not in ("InputError", "ComputeError"):
            for member, value in vars(obj).items():
                if not member.startswith("_"):
                    assert value.__doc__ and value.__doc__.strip(), f"{name}.{member}"
    assert "(n, 3)" in workspan.Spline.fit.__doc__ and "metres" in workspan.Spline.fit.__doc__
    assert issubclass(workspan.InputError, ValueError)
    assert issubclass(workspan.ComputeError, ValueError)
