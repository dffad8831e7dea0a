#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Open3D peer for bench/filters: statistical and radius outlier removal and voxel down-sampling.

Run with Debian's /usr/bin/python3 (python3-open3d 0.16). Reads an .xyz file (three numbers a
line), times Open3D's remove_statistical_outlier, remove_radius_outlier and voxel_down_sample
with the parameters given, and prints one JSON object with the median time (seconds) and the
number of points each kept. Only the algorithm is timed, not reading the file.

Parameters mean what they mean in workspan: --sor K counts the OTHER points (PCL's MeanK)
and --ror-min the OTHER points within the radius (PCL's MinNeighborsInRadius); Open3D counts
the point itself in both, so it gets K + 1 and --ror-min + 1.
"""
import argparse
import json
import statistics
import sys
import time

import numpy as np
import open3d as o3d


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
    parser.add_argument("--sor", action="append", default=[],
                        help="K,STD (repeatable): workspan's k other neighbours")
    parser.add_argument("--ror-radius", type=float, default=0.01)
    parser.add_argument("--ror-min", type=int, default=5)
    parser.add_argument("--voxel", type=float, default=0.002)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()

    points = np.loadtxt(args.path, dtype=np.float64, ndmin=2)
    if points.shape[1] != 3:
        sys.exit("open3d_filters.py: %s must hold three numbers a line" % args.path)
    cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))
    out = {"open3d": o3d.__version__, "samples": int(points.shape[0])}

    out["statistical"] = []
    for spec in args.sor:
        k, std = spec.split(",")
        # Open3D's neighbours include the point itself (distance 0): k + 1 of them give the
        # same mean distances up to the factor k / (k + 1), so the same threshold test.
        seconds, (_, kept) = timed(
            lambda: cloud.remove_statistical_outlier(nb_neighbors=int(k) + 1,
                                                     std_ratio=float(std)),
            args.repeat)
        out["statistical"].append({"k": int(k), "std": float(std), "seconds": seconds,
                                   "kept": len(kept)})

    seconds, (_, kept) = timed(
        lambda: cloud.remove_radius_outlier(nb_points=args.ror_min + 1, radius=args.ror_radius),
        args.repeat)
    out["radius"] = {"seconds": seconds, "kept": len(kept)}

    seconds, down = timed(lambda: cloud.voxel_down_sample(voxel_size=args.voxel), args.repeat)
    out["voxel"] = {"seconds": seconds, "kept": len(down.points)}
    print(json.dumps(out))


if __name__ == "__main__":
    main()
