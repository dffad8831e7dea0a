# SPDX-License-Identifier: GPL-3.0-or-later
# The line sets `map --export` and the figures write, as a viewer reads them: VTK's PLY reader
# (ParaView's) shows a PLY edge element as bare points, and the *_tubes.ply beside each line
# set as the triangles of thin tubes, one per segment.
import pytest

vtk = pytest.importorskip("vtkmodules.all", reason="python3-vtk9 is not installed")


def read_ply(path):
    reader = vtk.vtkPLYReader()
    reader.SetFileName(str(path))
    reader.Update()
    return reader.GetOutput()


def test_rays_and_their_tubes_in_vtk(cli, tmp_path):
    for scenario, seed in (("container", 1), ("mug", 2)):
        cli("simulate", "--scenario", scenario, "--seed", seed, "--duration", 8, "--rate", 500,
            "-o", tmp_path / f"{scenario}.csv")
    cli("map", "--master", tmp_path / "container.csv", "--slave", tmp_path / "mug.csv",
        "-o", tmp_path / "m.json", "--export", tmp_path / "ex")
    lines = read_ply(tmp_path / "ex" / "landmark_rays.ply")
    tubes = read_ply(tmp_path / "ex" / "landmark_rays_tubes.ply")
    rays = 200  # 100 pairs, a ray on each side from its boundary's origin
    assert lines.GetNumberOfPoints() == rays + 2
    assert lines.GetNumberOfLines() == 0  # what a viewer shows of an edge element: points
    assert tubes.GetNumberOfPolys() == rays * 4 * (6 - 1)
    assert tubes.GetNumberOfPoints() == rays * 2 * 6
