#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Open3D peer for bench/boundary: convex hull and alpha shape of one point cloud.

Run with Debian's /usr/bin/python3 (python3-open3d 0.16). Reads an .xyz file (three numbers
a line), times Open3D's compute_convex_hull and create_from_point_cloud_alpha_shape (alpha is
a RADIUS in Open3D, a squared radius in CGAL), and prints one JSON object with the median
time of each and Open3D's own account of its mesh (volume when it calls the mesh watertight).
Only the algorithm is timed, not reading the file.
"""
import argparse
import json
import statistics
import sys
import time

import numpy as np
import open3d as o3d


def mesh_facts(mesh):
    facts = {
        "vertices": len(mesh.vertices),
        "faces": len(mesh.triangles),
        "watertight": bool(mesh.is_watertight()),
        "orientable": bool(mesh.is_orientable()),
        "volume_m3": None,
    }
    if facts["watertight"]:
        try:
            facts["volume_m3"] = float(mesh.get_volume())
        except RuntimeError:
            pass
    return facts


def timed(function, repeat):
    seconds = []
    result = None
    for _ in range(repeat):
        start = time.perf_counter()
        result = function()
        seconds.append(time.perf_counter() - start)
    return statistics.median(seconds), result


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--in", dest="path", required=True, help="point cloud, .xyz")
    parser.add_argument("--hull", action="store_true", help="time compute_convex_hull")
    parser.add_argument("--alpha", type=float, default=0.0,
                        help="time the alpha shape with this radius (metres); 0 = skip")
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()

    points = np.loadtxt(args.path, dtype=np.float64, ndmin=2)
    if points.shape[1] != 3:
        sys.exit("open3d_boundary.py: %s must hold three numbers a line" % args.path)
    cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))
    out = {"open3d": o3d.__version__, "samples": int(points.shape[0])}
    if args.hull:
        seconds, (hull, _) = timed(cloud.compute_convex_hull, args.repeat)
        out["hull"] = {"seconds": seconds, **mesh_facts(hull)}
    if args.alpha > 0.0:
        make = o3d.geometry.TriangleMesh.create_from_point_cloud_alpha_shape
        seconds, shape = timed(lambda: make(cloud, args.alpha), args.repeat)
        out["alpha_shape"] = {"seconds": seconds, "alpha_m": args.alpha, **mesh_facts(shape)}
    print(json.dumps(out))


if __name__ == "__main__":
    main()
