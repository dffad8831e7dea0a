# SPDX-License-Identifier: GPL-3.0-or-later
# The pipeline's stages from Python against the commands that run them on files.
import json

import numpy as np
import pytest

import workspan
from conftest import read_csv_columns, write_points_csv

SIM = ["--duration", "8", "--rate", "500"]


@pytest.fixture(scope="module")
def demos(tmp_path_factory, cli):
    """Two simulated demonstrations, written by the CLI: (folder, master csv, slave csv)."""
    d = tmp_path_factory.mktemp("demos")
    cli("simulate", "--scenario", "wrist", "--seed", 4, *SIM, "-o", d / "master.csv")
    cli("simulate", "--scenario", "pot", "--seed", 5, *SIM, "--outliers", 0.01,
        "-o", d / "slave.csv", "--truth", d / "pot.ply")
    return d


def test_simulate_is_the_clis_bit_for_bit(demos):
    cols = read_csv_columns(demos / "slave.csv")
    d = workspan.simulate("pot", 5, duration=8, rate=500, outliers=0.01)
    assert np.array_equal(d.t, cols["t"])
    assert np.array_equal(d.positions, np.column_stack([cols["x"], cols["y"], cols["z"]]))
    assert np.array_equal(d.outlier, cols["outlier"] == 1)
    assert d.outlier.any() and d.joints.shape[0] == 0
    arm = workspan.simulate("wrist", 4, duration=8, rate=500)
    assert np.array_equal(arm.positions, workspan.read_points(str(demos / "master.csv")))
    assert arm.joints.shape[0] == arm.positions.shape[0]
    # The truth of `simulate --truth`, exactly.
    V, F, report = workspan.scenario_truth("pot")
    TV, TF = workspan.read_mesh(str(demos / "pot.ply"))
    assert np.array_equal(V, TV) and np.array_equal(F, TF)
    assert report["volume"] == pytest.approx(workspan.volume((V, F)), rel=1e-12)
    with pytest.raises(workspan.InputError, match="scenario"):
        workspan.simulate("teapot", 1)


# Not hull="cgal": `workspan boundary --method convex --hull cgal` on master.csv aborts with
# "free(): invalid pointer" or runs for minutes (the library's CGAL hull, not the binding).
@pytest.mark.parametrize("demo,method,args", [
    ("master", "slices", {}), ("master", "convex", {}), ("master", "alpha-shape", {}),
    ("slave", "slices", {"axis": "x"}),
])
def test_boundary_is_the_clis(demos, cli, tmp_path, demo, method, args):
    P = workspan.read_points(str(demos / f"{demo}.csv"))
    flags = [x for k, v in args.items() for x in (f"--{k}", v)]
    cli("boundary", "--method", method, "--in", demos / f"{demo}.csv", "-o", tmp_path / "b.ply",
        "--report", tmp_path / "r.json", *flags)
    V, F, report = workspan.boundary(P, method, **args)
    CV, CF = workspan.read_mesh(str(tmp_path / "b.ply"))
    # Every method numbers its mesh the same in the module and the CLI (the alpha shape from
    # its vertices' coordinates, not CGAL's order in memory).
    assert np.array_equal(V, CV) and np.array_equal(F, CF)
    assert V.dtype == np.float64 and F.dtype == np.int32 and F.shape[1] == 3
    cli_report = json.loads((tmp_path / "r.json").read_text())
    for r in (report, cli_report):
        r.pop("seconds")
        r.pop("input", None)
        r.pop("output", None)
    assert report == cli_report
    # The measures on the same mesh.
    assert workspan.volume((V, F)) == report["volume_m3"]
    assert workspan.area((V, F)) == report["area_m2"]
    assert workspan.inside((V, F), P).mean() == report["fraction_inside"]
    assert workspan.check_mesh((V, F))["ok"]


def test_measures_on_known_shapes():
    # A unit cube: volume 1, area 6; a point inside, one outside; Hausdorff to a copy moved
    # by 0.25 along x is 0.25; IoU of the two is 0.75 / 1.25.
    V = np.array([[x, y, z] for x in (0.0, 1.0) for y in (0.0, 1.0) for z in (0.0, 1.0)])
    V, F, _ = workspan.boundary(V + 1e-9 * np.arange(24).reshape(8, 3), "convex")
    cube = (V, F)
    assert workspan.volume(cube) == pytest.approx(1.0, abs=1e-7)
    assert workspan.area(cube) == pytest.approx(6.0, abs=1e-7)
    inside = workspan.inside(cube, np.array([[0.5, 0.5, 0.5], [1.5, 0.5, 0.5]]))
    assert inside.tolist() == [True, False]
    moved = (V + [0.25, 0, 0], F)
    assert workspan.hausdorff(cube, moved) == pytest.approx(0.25, abs=1e-6)
    assert workspan.hausdorff(cube, cube) == pytest.approx(0, abs=1e-12)
    assert workspan.iou(cube, moved) == pytest.approx(0.75 / 1.25, abs=1e-6)
    # Two cubes apart are a valid boundary of two solids, which landmarks refuse as a workspace.
    two = (np.vstack([V, V + 3.0]), np.vstack([F, F + len(V)]))
    check = workspan.check_mesh(two)
    assert check["ok"] and (check["solids"], check["cavities"], check["cavity_volume"]) == (2, 0, 0)
    assert (workspan.check_mesh(cube)["solids"], workspan.check_mesh(cube)["cavities"]) == (1, 0)
    with pytest.raises(workspan.InputError, match="is 2 separate solids"):
        workspan.landmarks(cube, two)
    # Faces that name missing vertices, and open meshes, are refused.
    with pytest.raises(workspan.InputError, match="face 0 names vertex 99"):
        workspan.volume((V, np.array([[0, 1, 99]])))
    with pytest.raises(workspan.InputError, match="integer"):
        workspan.volume((V, F.astype(float)))
    with pytest.raises(workspan.InputError):
        workspan.inside((V, F[:-1]), V)


@pytest.mark.parametrize("method,flags", [("fibonacci", {"count": 60}),
                                          ("paper-rays", {"d": 6, "centre": "deepest"})])
def test_landmarks_are_the_clis(demos, cli, tmp_path, method, flags):
    master = workspan.boundary(workspan.read_points(str(demos / "master.csv")), "convex")[:2]
    slave = workspan.read_mesh(str(demos / "pot.ply"))
    cli("boundary", "--method", "convex", "--in", demos / "master.csv", "-o", tmp_path / "m.ply")
    args = [x for k, v in flags.items() for x in (f"--{k}", v)]
    cli("landmarks", "--master", tmp_path / "m.ply", "--slave", demos / "pot.ply", "--method",
        method, *args, "-o", tmp_path / "pairs.csv", "--report", tmp_path / "r.json")
    M, S, report = workspan.landmarks(master, slave, method, **flags)
    c = read_csv_columns(tmp_path / "pairs.csv")
    assert np.array_equal(M, np.column_stack([c["mx"], c["my"], c["mz"]]))
    assert np.array_equal(S, np.column_stack([c["sx"], c["sy"], c["sz"]]))
    assert report == json.loads((tmp_path / "r.json").read_text())
    with pytest.raises(workspan.InputError, match="unknown|landmark method"):
        workspan.landmarks(master, slave, "random")


@pytest.mark.parametrize("kwargs,flags", [
    ({"ror": (0.005, 2), "downsample": 900}, ["--ror", "0.005,2", "--downsample", "900"]),
    ({"sor": True, "voxel": 0.004}, ["--sor", "--voxel", "0.004"]),
    ({"ror": True, "backend": "pcl"}, ["--ror", "--backend", "pcl"]),
])
def test_filter_keeps_the_clis_rows(demos, cli, tmp_path, kwargs, flags):
    P = workspan.read_points(str(demos / "slave.csv"))
    kept, reports = workspan.filter(P, **kwargs, return_reports=True)
    assert np.array_equal(workspan.filter(P, **kwargs), kept)
    out = cli("filter", "--in", demos / "slave.csv", *flags, "-o", tmp_path / "f.csv").stdout
    assert np.array_equal(P[kept], workspan.read_points(str(tmp_path / "f.csv")))
    assert kept.dtype == np.int64 and np.all(np.diff(kept) > 0)
    for r in reports:
        assert r["summary"] in out


def test_filter_bad_steps():
    P = workspan.simulate("mug", 1, duration=2, rate=200).positions
    with pytest.raises(workspan.InputError, match="no step"):
        workspan.filter(P)
    with pytest.raises(workspan.InputError, match="sor takes 2 values"):
        workspan.filter(P, sor=3)
    with pytest.raises(workspan.InputError, match="ror"):
        workspan.filter(P, ror=(-1.0, 2))


@pytest.mark.parametrize("kwargs,message", [
    ({"sor": ("a", 2)}, "'sor' must be a number; got str 'a'"),
    ({"ror": "abc"}, "'ror' must be a number; got str 'abc'"),
    ({"voxel": [0.01, None]}, "'voxel' must be a number; got NoneType None"),
    ({"downsample": 2.5}, "'downsample' must be an integer; got float 2.5"),
    ({"downsample": True}, "'downsample' must be an integer; got bool True"),
])
def test_filter_arguments_of_the_wrong_type(kwargs, message):
    P = workspan.simulate("mug", 1, duration=2, rate=200).positions
    with pytest.raises(workspan.InputError) as e:
        workspan.filter(P, **kwargs)
    assert str(e.value) == message


# The recommended preset's radial model on a demonstration's slave boundary takes a minute
# here (the refinement of g(master boundary) reaches 100,002 vertices); it runs on the known
# slave boundary below, in seconds.
@pytest.mark.parametrize("preset,kwargs,flags", [
    ("paper", {"allow_folds": True}, ["--allow-folds"]),
    ("recommended", {"model": "flow"}, ["--model", "flow"]),
    ("recommended", {"model": "tps", "kernel": "biharmonic", "allow_folds": True},
     ["--model", "tps", "--kernel", "biharmonic", "--allow-folds"]),
])
def test_map_is_the_clis(demos, cli, tmp_path, preset, kwargs, flags):
    master = workspan.read_points(str(demos / "master.csv"))
    slave = workspan.read_points(str(demos / "slave.csv"))
    cli("map", "--master", demos / "master.csv", "--slave", demos / "slave.csv", "--preset",
        preset, *flags, "-o", tmp_path / "cli.json", "--export", tmp_path / "export")
    # the CLI reads the rate from the CSV's t column; the arrays have none
    r = workspan.map(master, slave, preset=preset, rate=500, **kwargs)
    r.save(str(tmp_path / "py.json"))
    assert (tmp_path / "py.json").read_bytes() == (tmp_path / "cli.json").read_bytes()
    # The pieces are the export's.
    exp = tmp_path / "export"
    for name, mesh in [("master_boundary", r.master_boundary), ("slave_boundary", r.slave_boundary),
                       ("mapped_master_boundary", r.mapped_master_boundary)]:
        files = list(exp.glob(f"{name}*.ply"))
        assert files, f"no {name} in {sorted(p.name for p in exp.iterdir())}"
        V, F = workspan.read_mesh(str(files[0]))
        # Face by face, by coordinates: the reader merges coincident vertices of the image.
        assert np.array_equal(V[F], mesh[0][mesh[1]])
    cli_report = json.loads((exp / "report.json").read_text())
    report = r.report
    assert report["fit"]["max_residual_m"] == cli_report["fit"]["max_residual_m"]
    assert report["pipeline"] == cli_report["pipeline"]
    M, S = r.landmarks
    assert M.shape == S.shape and M.shape[0] == report["pipeline"]["counts"]["pairs"]
    g = workspan.Map.load(str(tmp_path / "cli.json"))
    assert g.model == r.mapping.model == (kwargs.get("model") or
                                          ("radial" if preset == "recommended" else "tps"))
    assert np.array_equal(g(master[:200]), r.mapping(master[:200]))
    assert np.array_equal(g.slave_boundary[0], r.slave_boundary[0])
    assert np.array_equal(r.master_kept, np.arange(len(master))[r.master_kept])
    assert (g.spline is None) == (g.model != "tps")


def test_map_errors_are_the_clis(demos, cli, tmp_path):
    master = workspan.read_points(str(demos / "master.csv"))
    with pytest.raises(workspan.InputError, match="^map: "):
        workspan.map(master, master, preset="fast")
    with pytest.raises(workspan.InputError, match="not both"):
        workspan.map(master)
    r = cli("map", "--master", demos / "master.csv", "--slave", demos / "slave.csv", "--lambda",
            "-1", "-o", tmp_path / "m.json", check=False)
    with pytest.raises(workspan.InputError) as e:
        workspan.map(master, master, lam=-1.0)
    from conftest import cli_error
    assert str(e.value) == cli_error(r)


# A keyword argument of the wrong type is named with what it got (pybind11's own cast says
# "Unable to cast Python instance to C++ type", naming neither); a bool is not a number.
@pytest.mark.parametrize("kwargs,message", [
    ({"end_slope": "0.5"}, "map: 'end_slope' must be a number; got str '0.5'"),
    ({"master_sharpness": True}, "map: 'master_sharpness' must be a number; got bool True"),
    ({"slave_sharpness": [200]}, "map: 'slave_sharpness' must be a number; got list [200]"),
    ({"margin": "0"}, "map: 'margin' must be a number; got str '0'"),
    ({"smoothness_goal": None, "rate": "1000"}, "map: 'rate' must be a number; got str '1000'"),
    ({"lam": "0"}, "map: 'lam' must be a number; got str '0'"),
    ({"count": 100.5}, "map: 'count' must be an integer; got float 100.5"),
    ({"count": 2**40}, "map: 'count' 1099511627776 is out of range"),
    ({"model": 3}, "map: 'model' must be a string; got int 3"),
    ({"filter": 5}, "map: 'filter' must be a string; got int 5"),
    ({"centre": b"deepest"}, "map: 'centre' must be a string; got bytes b'deepest'"),
])
def test_map_arguments_of_the_wrong_type(demos, kwargs, message):
    master = workspan.read_points(str(demos / "master.csv"))
    with pytest.raises(workspan.InputError) as e:
        workspan.map(master, master, **kwargs)
    assert str(e.value) == message


def test_map_takes_numpy_scalars_as_numbers(demos):
    master = workspan.read_points(str(demos / "master.csv"))
    # Refused for its value, not its type: the numpy scalars are read as the numbers they are.
    with pytest.raises(workspan.InputError, match="end_slope 2 is outside"):
        workspan.map(master, master, end_slope=np.float64(2.0), count=np.int64(50))


def test_map_onto_a_known_slave_boundary(demos, cli, tmp_path):
    master = workspan.read_points(str(demos / "master.csv"))
    pot = workspan.read_mesh(str(demos / "pot.ply"))
    cli("map", "--master", demos / "master.csv", "--slave-boundary", demos / "pot.ply",
        "-o", tmp_path / "cli.json")
    r = workspan.map(master, slave_boundary=pot, rate=500)
    r.save(str(tmp_path / "py.json"))
    assert (tmp_path / "py.json").read_bytes() == (tmp_path / "cli.json").read_bytes()
    assert np.array_equal(r.slave_boundary[0], pot[0])
    # The radial model's roundings, as the flags set them.
    cli("map", "--master", demos / "master.csv", "--slave-boundary", demos / "pot.ply",
        "--master-sharpness", "120", "--slave-sharpness", "400", "--margin", "0",
        "-o", tmp_path / "cli_sharp.json")
    sharp = workspan.map(master, slave_boundary=pot, master_sharpness=120.0,
                         slave_sharpness=400.0, margin=0.0, rate=500)
    sharp.save(str(tmp_path / "py_sharp.json"))
    assert (tmp_path / "py_sharp.json").read_bytes() == (tmp_path / "cli_sharp.json").read_bytes()
    assert (tmp_path / "py_sharp.json").read_bytes() != (tmp_path / "py.json").read_bytes()
    hulls = json.loads((tmp_path / "py_sharp.json").read_text())["hulls"]
    assert hulls["master_sharpness"] == 120.0 and hulls["sharpness"] == 400.0
    assert hulls["margin"] == 0.0
    with pytest.raises(workspan.InputError, match="master_sharpness"):
        workspan.map(master, slave_boundary=pot, master_sharpness=0.0)
    # The shell's end slope: 1 writes the version-3 file, the default 0.5 version 4.
    cli("map", "--master", demos / "master.csv", "--slave-boundary", demos / "pot.ply",
        "--end-slope", "1", "-o", tmp_path / "cli_v3.json")
    v3 = workspan.map(master, slave_boundary=pot, end_slope=1.0, rate=500)
    v3.save(str(tmp_path / "py_v3.json"))
    assert (tmp_path / "py_v3.json").read_bytes() == (tmp_path / "cli_v3.json").read_bytes()
    assert json.loads((tmp_path / "py_v3.json").read_text())["version"] == 3
    default = json.loads((tmp_path / "py.json").read_text())
    assert default["version"] == 4 and default["hulls"]["shell_end_slope"] == 0.5
    with pytest.raises(workspan.InputError, match="end_slope"):
        workspan.map(master, slave_boundary=pot, end_slope=0.0)


def test_clamp_is_apply_clamp(demos, cli, tmp_path):
    master = workspan.read_points(str(demos / "master.csv"))
    cli("map", "--master", demos / "master.csv", "--slave", demos / "slave.csv", "--preset",
        "paper", "--allow-folds", "-o", tmp_path / "m.json")
    g = workspan.Map.load(str(tmp_path / "m.json"))
    P = 1.3 * (master[::7] - master.mean(0)) + master.mean(0)  # beyond the recording too
    write_points_csv(tmp_path / "p.csv", P)
    out = cli("apply", tmp_path / "m.json", "--in", tmp_path / "p.csv", "-o", tmp_path / "q.csv",
              "--clamp").stdout
    q = read_csv_columns(tmp_path / "q.csv")
    clamped = g(P, clamp=True)
    assert np.array_equal(clamped, np.column_stack([q["x"], q["y"], q["z"]]))
    moved = int(np.any(clamped != g(P), axis=1).sum())
    assert moved > 0 and f"clamped {moved} of {len(P)} points" in out
    mask = np.any(clamped != g(P), axis=1)
    assert not workspan.inside(g.slave_boundary, g(P)[mask]).any()  # only outputs outside moved
    # Another boundary (the pot's truth) wins, as --boundary does.
    cli("apply", tmp_path / "m.json", "--in", tmp_path / "p.csv", "-o", tmp_path / "r.csv",
        "--clamp", "--boundary", demos / "pot.ply")
    r = read_csv_columns(tmp_path / "r.csv")
    pot = workspan.read_mesh(str(demos / "pot.ply"))
    assert np.array_equal(g(P, clamp=True, boundary=pot), np.column_stack([r["x"], r["y"], r["z"]]))
    with pytest.raises(workspan.InputError, match="only used with clamp=True"):
        g(P, boundary=pot)
    assert g.spline.slave_boundary is not None  # the spline of the file keeps it
    fitted = workspan.Spline.fit(g.source, g.target, kernel="paper")
    with pytest.raises(workspan.InputError, match="needs the slave boundary"):
        fitted(P, clamp=True)
    # A carried boundary moved off the slave landmarks is refused, as apply --clamp refuses it.
    j = json.loads((tmp_path / "m.json").read_text())
    for v in j["slave_boundary"]["vertices"]:
        v[0] += 5.0
    (tmp_path / "moved.json").write_text(json.dumps(j))
    moved_map = workspan.Map.load(str(tmp_path / "moved.json"))
    with pytest.raises(workspan.InputError, match="not the boundary the mapping was fitted to"):
        moved_map(P, clamp=True)
    assert np.array_equal(moved_map(P), g(P))  # without clamp=True it is not used


def test_map_softens_its_roundings_as_the_cli_does(demos, cli, tmp_path):
    # A goal no rounding meets: both softenings are tried, the softest kept, as `workspan map
    # --smoothness-goal` does; the rate makes the goal per second.
    master = workspan.read_points(str(demos / "master.csv"))
    pot = workspan.read_mesh(str(demos / "pot.ply"))
    cli("map", "--master", demos / "master.csv", "--slave-boundary", demos / "pot.ply",
        "--smoothness-goal", "1e-9", "-o", tmp_path / "cli.json")
    r = workspan.map(master, slave_boundary=pot, smoothness_goal=1e-9, rate=500)
    r.save(str(tmp_path / "py.json"))
    assert (tmp_path / "py.json").read_bytes() == (tmp_path / "cli.json").read_bytes()
    rounding = r.report["fit"]["rounding"]
    assert rounding["factor"] == 0.65 and len(rounding["smoothness_tried_per_s"]) == 3
    q = r.report["check"]["quality"]
    assert q["sample_rate_hz"] == 500
    assert rounding["smoothness_tried_per_s"][-1] == q["smoothness_p999_per_s"]
    hulls = json.loads((tmp_path / "py.json").read_text())["hulls"]
    assert hulls["master_sharpness"] == 0.65 * 60 and hulls["sharpness"] == 0.65 * 200
    with pytest.raises(workspan.InputError,
                       match="rate 0 must be the master recording.s sample rate"):
        workspan.map(master, slave_boundary=pot, rate=0)
