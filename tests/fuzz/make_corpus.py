#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Write the seed corpus of the fuzz targets (tests/fuzz/corpus/<target>/) from datasets/.

Every seed is small: the demonstrations are cut to their first rows, the meshes are the
container's box (datasets/container_truth.ply, 8 vertices, 12 triangles) in every mesh format,
and the glTF/GLB seeds are the tetrahedron of tests/io/test_mesh_check.cpp. The mapping-file
seeds are written by `workspan map` on datasets/ when a workspan executable is given:

    tests/fuzz/make_corpus.py [build/bin/workspan]

The corpus is committed; run this again only to change it.
"""
import base64
import json
import os
import struct
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
DATA = os.path.join(ROOT, "datasets")


def put(target, name, content):
    folder = os.path.join(HERE, "corpus", target)
    os.makedirs(folder, exist_ok=True)
    mode = "wb" if isinstance(content, bytes) else "w"
    with open(os.path.join(folder, name), mode) as f:
        f.write(content)


def head(name, lines):
    with open(os.path.join(DATA, name)) as f:
        return "".join(f.readlines()[:lines])


def rows(name, count):
    """The first `count` data rows of a demonstration: (header, [[floats], ...])."""
    text = head(name, count + 1).splitlines()
    return text[0].split(","), [[float(v) for v in line.split(",")] for line in text[1:]]


def box():
    """The container's box: vertices and triangles from datasets/container_truth.ply."""
    lines = open(os.path.join(DATA, "container_truth.ply")).read().splitlines()
    body = lines[lines.index("end_header") + 1:]
    V = [[float(v) for v in line.split()] for line in body[:8]]
    F = [[int(v) for v in line.split()[1:]] for line in body[8:20]]
    return V, F


def ply_binary(V, F, fmt, scalar, extra=None):
    endian = "<" if fmt == "binary_little_endian" else ">"
    code = {"float": "f", "double": "d"}[scalar]
    header = "ply\nformat %s 1.0\ncomment seed\nelement vertex %d\n" % (fmt, len(V))
    header += "".join("property %s %s\n" % (scalar, c) for c in "xyz")
    if extra:
        header += "property uchar %s\n" % extra
    if F:
        header += "element face %d\nproperty list uchar int vertex_indices\n" % len(F)
    header += "end_header\n"
    out = header.encode()
    for i, v in enumerate(V):
        out += struct.pack(endian + code * 3, *v)
        if extra:
            out += struct.pack("B", i % 256)
    for f in F:
        out += struct.pack(endian + "B" + "i" * len(f), len(f), *f)
    return out


def points():
    cols, R = rows("wrist_demo.csv", 40)
    put("csv", "wrist_head.csv", head("wrist_demo.csv", 41))
    put("csv", "outliers_head.csv", "# cut from datasets/container_outliers_demo.csv\n" +
        head("container_outliers_demo.csv", 25))
    put("csv", "xyz_reordered.csv", "z,y,x\n" + "".join(
        "%r,%r,%r\n" % (r[3], r[2], r[1]) for r in R[:10]))
    P = [r[1:4] for r in R]
    put("xyz", "wrist_head.xyz", "# x y z\n" + "".join("%r %r %r\n" % tuple(p) for p in P))
    put("xyz", "tabs.xyz", "".join("%r\t%r  %r\n" % tuple(p) for p in P[:8]))
    V, F = box()
    put("ply_points", "box_ascii.ply", open(os.path.join(DATA, "container_truth.ply")).read())
    put("ply_points", "points_le_double.ply", ply_binary(P[:20], [], "binary_little_endian",
                                                         "double", extra="outlier"))
    put("ply_points", "points_be_float.ply", ply_binary(P[:20], [], "binary_big_endian", "float"))
    put("ply_points", "points_ascii_t.ply",
        "ply\nformat ascii 1.0\nelement vertex 10\nproperty float t\nproperty float x\n"
        "property float y\nproperty float z\nend_header\n" +
        "".join("%r %r %r %r\n" % tuple(r) for r in R[:10]))
    pcd_header = ("# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z t\n"
                  "SIZE 4 4 4 8\nTYPE F F F F\nCOUNT 1 1 1 1\nWIDTH %d\nHEIGHT 1\n"
                  "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS %d\n")
    put("pcd", "wrist_ascii.pcd", pcd_header % (15, 15) + "DATA ascii\n" + "".join(
        "%r %r %r %r\n" % (r[1], r[2], r[3], r[0]) for r in R[:15]))
    binary = (pcd_header % (15, 15) + "DATA binary\n").encode()
    for r in R[:15]:
        binary += struct.pack("<fffd", r[1], r[2], r[3], r[0])
    put("pcd", "wrist_binary.pcd", binary)
    put("pcd", "u8_field.pcd",
        "VERSION 0.7\nFIELDS x y z label\nSIZE 4 4 4 1\nTYPE F F F U\nCOUNT 1 1 1 1\n"
        "WIDTH 3\nHEIGHT 1\nPOINTS 3\nDATA ascii\n0 0 0 1\n1 0 0 2\n0 1 0 255\n")


def meshes():
    V, F = box()
    put("ply_mesh", "container_truth.ply", open(os.path.join(DATA, "container_truth.ply")).read())
    put("ply_mesh", "box_le_double.ply", ply_binary(V, F, "binary_little_endian", "double"))
    put("ply_mesh", "box_be_float.ply", ply_binary(V, F, "binary_big_endian", "float"))
    quads = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]]
    put("ply_mesh", "box_quads_ascii.ply",
        "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nproperty float y\n"
        "property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n"
        "element face 6\nproperty list uchar int vertex_indices\nend_header\n" +
        "".join("%r %r %r 10 20 30\n" % tuple(v) for v in V) +
        "".join("4 %d %d %d %d\n" % tuple(q) for q in quads))
    put("off", "box.off", "OFF\n8 12 0\n" + "".join("%r %r %r\n" % tuple(v) for v in V) +
        "".join("3 %d %d %d\n" % tuple(f) for f in F))
    put("off", "box_quads.off", "OFF\n# quads\n8 6 12\n" +
        "".join("%r %r %r\n" % tuple(v) for v in V) +
        "".join("4 %d %d %d %d\n" % tuple(q) for q in quads))
    put("obj", "box.obj", "# box\no box\n" + "".join("v %r %r %r\n" % tuple(v) for v in V) +
        "".join("f %d %d %d\n" % tuple(i + 1 for i in f) for f in F))
    put("obj", "box_vt_vn.obj", "mtllib none.mtl\ng box\n" +
        "".join("v %r %r %r\n" % tuple(v) for v in V) + "vt 0 0\nvt 1 0\nvt 0 1\n" +
        "vn 0 0 1\nvn 0 0 -1\nusemtl m\ns 1\n" +
        "".join("f %d/1/1 %d/2/2 %d/3/1\n" % tuple(i + 1 for i in f) for f in F[:6]) +
        "".join("f %d//1 %d//2 %d//1\n" % tuple(i - 8 for i in f) for f in F[6:]))
    put("obj", "box_quads.obj", "".join("v %r %r %r\n" % tuple(v) for v in V) +
        "".join("f %d %d %d %d\n" % tuple(i + 1 for i in q) for q in quads))

    def normal(f):
        a, b, c = (V[i] for i in f)
        u = [b[k] - a[k] for k in range(3)]
        w = [c[k] - a[k] for k in range(3)]
        return [u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]]

    text = "solid box\n"
    for f in F:
        text += " facet normal %r %r %r\n  outer loop\n" % tuple(normal(f))
        text += "".join("   vertex %r %r %r\n" % tuple(V[i]) for i in f)
        text += "  endloop\n endfacet\n"
    put("stl_ascii", "box.stl", text + "endsolid box\n")
    put("stl_ascii", "tri.stl", "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n"
        "vertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n")
    binary = b"binary STL seed".ljust(80, b" ") + struct.pack("<I", len(F))
    for f in F:
        binary += struct.pack("<3f", *normal(f))
        for i in f:
            binary += struct.pack("<3f", *V[i])
        binary += struct.pack("<H", 0)
    put("stl_binary", "box_binary.stl", binary)
    # A binary STL whose header starts with "solid", as some exporters write.
    put("stl_binary", "solid_header_binary.stl", b"solid but binary".ljust(80, b" ") +
        binary[80:84 + 50 * 2].replace(struct.pack("<I", len(F)), struct.pack("<I", 2), 1))


def gltf():
    data = b"".join(struct.pack("<f", c) for c in
                    [0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1])
    data += b"".join(struct.pack("<H", i) for i in [0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3])

    def doc(buffer, nodes='[{"mesh": 0}]', extra=""):
        return ('{"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],\n'
                ' "nodes": %s,\n'
                ' "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1,'
                ' "mode": 4}]}],\n'
                ' "buffers": [%s],\n'
                ' "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 48},\n'
                '                 {"buffer": 0, "byteOffset": 48, "byteLength": 24}],\n'
                ' "accessors": [\n'
                '  {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",'
                ' "min": [0, 0, 0], "max": [1, 1, 1]},\n'
                '  {"bufferView": 1, "componentType": 5123, "count": 12, "type": "SCALAR"}]%s\n'
                '}\n') % (nodes, buffer, extra)

    embedded = ('{"byteLength": 72, "uri": "data:application/octet-stream;base64,%s"}'
                % base64.b64encode(data).decode())
    put("gltf", "tetrahedron.gltf", doc(embedded))
    put("gltf", "tetrahedron_nodes.gltf", doc(
        embedded, nodes='[{"children": [1], "translation": [1, 2, 3], "scale": [2, 2, 2]},'
        ' {"mesh": 0, "rotation": [0, 0, 0.7071068, 0.7071068]}]'))
    put("gltf", "tetrahedron_matrix.gltf", doc(
        embedded, nodes='[{"mesh": 0, "matrix": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0.5,0,0,1]}]'))

    def glb(json_text, binary):
        j = json_text.encode()
        j += b" " * (-len(j) % 4)
        binary += b"\0" * (-len(binary) % 4)
        out = b"glTF" + struct.pack("<II", 2, 12 + 8 + len(j) + 8 + len(binary))
        out += struct.pack("<I", len(j)) + b"JSON" + j
        out += struct.pack("<I", len(binary)) + b"BIN\0" + binary
        return out

    put("glb", "tetrahedron.glb", glb(doc('{"byteLength": 72}'), data))
    put("glb", "tetrahedron_nodes.glb", glb(doc(
        '{"byteLength": 72}', nodes='[{"children": [1], "translation": [1, 2, 3]},'
        ' {"mesh": 0, "scale": [1, 2, 3]}]'), data))


def filters():
    for i, spec in enumerate(["sor", "sor=8,1.5", "ror", "ror=0.005,2", "voxel", "voxel=0.02",
                              "downsample=50", "ror;downsample=5000",
                              "sor=4,1;ror=0.02,1;voxel=0.005;downsample=20", "none"]):
        put("filter_spec", "spec%02d.txt" % i, spec)


def mappings(workspan):
    with tempfile.TemporaryDirectory() as tmp:
        master = os.path.join(tmp, "master.csv")
        with open(master, "w") as f:
            f.write(open(os.path.join(DATA, "wrist_demo.csv")).read())
        runs = [("tps_paper", ["--model", "tps", "--kernel", "paper"]),
                ("tps_wendland", ["--model", "tps", "--kernel", "wendland", "--support", "0.3"]),
                ("radial", ["--model", "radial"]),
                ("flow", ["--model", "flow"])]
        for name, flags in runs:
            out = os.path.join(tmp, name + ".json")
            subprocess.run([workspan, "map", "--master", master, "--slave-boundary",
                            os.path.join(DATA, "container_truth.ply"), "--count", "12",
                            "--allow-folds", "-o", out] + flags, check=True,
                           stdout=subprocess.DEVNULL)
            text = json.dumps(json.load(open(out)), separators=(",", ":"))
            for target in ("mapping_file", "mapping_eval"):
                put(target, name + ".json", text + "\n")


points()
meshes()
gltf()
filters()
if len(sys.argv) > 1:
    mappings(sys.argv[1])
