// SPDX-License-Identifier: GPL-3.0-or-later
// The glTF 2.0 reader (io/gltf.h): node transforms along the hierarchy, several primitives,
// GLB buffers, strips and fans, sparse accessors, and the faults it names by position.
#include <Eigen/Geometry>
#include <array>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "common/error.h"
#include "io/mesh_io.h"
#include "mesh/exact/measures.h"
#include "support/support.h"

using Catch::Matchers::Contains;
using workspan::TriangleMesh;
using workspan::test::append_le;
using workspan::test::base64;
using workspan::test::ScratchDir;
using workspan::test::write_text;
using workspan::test::written_mesh_error;

namespace {

std::string joined(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& s : items) out += (out.empty() ? "" : ",\n  ") + s;
  return "[" + out + "]";
}

/// A glTF 2.0 document built piece by piece: one buffer, written as a data URI (.gltf) or as
/// the BIN chunk of a GLB.
struct Gltf {
  std::string bin;
  std::vector<std::string> views, accessors, meshes, nodes;
  std::string scenes = "[{\"nodes\": [0]}]";
  std::string extra;  // more top-level members, each followed by ','

  int view(const std::string& bytes) {
    while (bin.size() % 4 != 0) bin += '\0';
    views.push_back("{\"buffer\": 0, \"byteOffset\": " + std::to_string(bin.size()) +
                    ", \"byteLength\": " + std::to_string(bytes.size()) + "}");
    bin += bytes;
    return static_cast<int>(views.size()) - 1;
  }
  int accessor(const std::string& body) {
    accessors.push_back("{" + body + "}");
    return static_cast<int>(accessors.size()) - 1;
  }
  int positions(const std::vector<float>& xyz) {
    std::string bytes;
    for (const float c : xyz) append_le(bytes, c);
    return accessor("\"bufferView\": " + std::to_string(view(bytes)) +
                    ", \"componentType\": 5126, \"count\": " + std::to_string(xyz.size() / 3) +
                    ", \"type\": \"VEC3\"");
  }
  int indices(const std::vector<std::uint32_t>& index) {
    std::string bytes;
    for (const std::uint32_t i : index) append_le(bytes, static_cast<std::uint16_t>(i));
    return accessor("\"bufferView\": " + std::to_string(view(bytes)) +
                    ", \"componentType\": 5123, \"count\": " + std::to_string(index.size()) +
                    ", \"type\": \"SCALAR\"");
  }
  /// A primitive of accessors `position` and `index` (-1: none) in `mode`.
  static std::string primitive(int position, int index = -1, int mode = 4) {
    return "{\"attributes\": {\"POSITION\": " + std::to_string(position) + "}" +
           (index >= 0 ? ", \"indices\": " + std::to_string(index) : "") +
           ", \"mode\": " + std::to_string(mode) + "}";
  }
  int mesh(const std::vector<std::string>& primitives) {
    meshes.push_back("{\"primitives\": " + joined(primitives) + "}");
    return static_cast<int>(meshes.size()) - 1;
  }
  int node(const std::string& body) {
    nodes.push_back("{" + body + "}");
    return static_cast<int>(nodes.size()) - 1;
  }

  std::string json(const std::string& buffer) const {
    return "{\"asset\": {\"version\": \"2.0\"},\n " + extra +
           "\"scene\": 0, \"scenes\": " + scenes + ",\n \"nodes\": " + joined(nodes) +
           ",\n \"meshes\": " + joined(meshes) + ",\n \"buffers\": [" + buffer +
           "],\n \"bufferViews\": " + joined(views) + ",\n \"accessors\": " + joined(accessors) +
           "\n}\n";
  }
  std::string gltf() const {
    return json("{\"byteLength\": " + std::to_string(bin.size()) +
                ", \"uri\": \"data:application/octet-stream;base64," + base64(bin) + "\"}");
  }
  /// The GLB container of the document, with `bin` as its BIN chunk.
  std::string glb() const {
    return workspan::test::glb(json("{\"byteLength\": " + std::to_string(bin.size()) + "}"), bin);
  }
};

const std::vector<float> kTetrahedron = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
const std::vector<std::uint32_t> kTetrahedronFaces = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};

/// The unit tetrahedron in one node whose members are `node` (", \"translation\": ...").
Gltf tetrahedron(const std::string& node = "") {
  Gltf g;
  const int position = g.positions(kTetrahedron);  // accessors[0]
  const int index = g.indices(kTetrahedronFaces);
  g.mesh({Gltf::primitive(position, index)});
  g.node("\"mesh\": 0" + node);
  return g;
}

TriangleMesh read(const ScratchDir& dir, const std::string& name, const std::string& bytes) {
  write_text(dir / name, bytes);
  return workspan::read_mesh(dir / name);
}

/// `m`'s vertices are the tetrahedron's through `world`, to `margin`, and its faces its own.
void check_tetrahedron(const TriangleMesh& m, const Eigen::Affine3d& world, double margin) {
  REQUIRE(m.V.rows() == 4);
  REQUIRE(m.F.rows() == 4);
  for (Eigen::Index i = 0; i < 4; ++i) {
    const Eigen::Vector3d expected =
        world *
        Eigen::Vector3d(kTetrahedron[3 * i], kTetrahedron[3 * i + 1], kTetrahedron[3 * i + 2]);
    for (int c = 0; c < 3; ++c) CHECK(m.V(i, c) == Approx(expected[c]).margin(margin));
  }
  for (Eigen::Index f = 0; f < 4; ++f) {
    for (int c = 0; c < 3; ++c)
      CHECK(m.F(f, c) == static_cast<int>(kTetrahedronFaces[static_cast<std::size_t>(3 * f + c)]));
  }
}

std::string quaternion(const Eigen::Quaterniond& q) {
  char text[128];
  std::snprintf(text, sizeof text, "[%.17g, %.17g, %.17g, %.17g]", q.x(), q.y(), q.z(), q.w());
  return text;
}

}  // namespace

TEST_CASE("gltf: a translated node moves every vertex by its translation, in double precision",
          "[io][gltf]") {
  ScratchDir dir;
  const TriangleMesh m =
      read(dir, "t.gltf", tetrahedron(", \"translation\": [0.1, -0.25, 2.5]").gltf());
  check_tetrahedron(m, Eigen::Affine3d(Eigen::Translation3d(0.1, -0.25, 2.5)), 0);
  // The float coordinate plus the double translation, exactly (not rounded to float).
  CHECK(m.V(1, 0) == 1.0 + 0.1);
  CHECK(m.V(3, 2) == 1.0 + 2.5);
  CHECK(m.V(0, 0) != static_cast<double>(0.1f));
  // assimp 5.2 took a transform within 0.01 of the identity for the identity: not here.
  const TriangleMesh small =
      read(dir, "s.gltf", tetrahedron(", \"translation\": [0.005, 0, 0]").gltf());
  CHECK(small.V(0, 0) == 0.005);
}

TEST_CASE("gltf: a rotated node rotates, and a hierarchy composes parent before child",
          "[io][gltf]") {
  ScratchDir dir;
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.5, Eigen::Vector3d(1, 2, 3).normalized()));
  const TriangleMesh rotated =
      read(dir, "r.gltf", tetrahedron(", \"rotation\": " + quaternion(q)).gltf());
  check_tetrahedron(rotated, Eigen::Affine3d(q), 1e-15);
  CHECK(workspan::volume(rotated) == Approx(1.0 / 6.0).epsilon(1e-14));

  // A parent scaling and translating, a child rotating and scaling: world = parent * child.
  Gltf g = tetrahedron(", \"rotation\": " + quaternion(q) + ", \"scale\": [2, 3, 4]");
  g.node("\"children\": [0], \"translation\": [1, 2, 3], \"scale\": [0.001, 0.001, 0.001]");
  g.scenes = "[{\"nodes\": [1]}]";
  const TriangleMesh nested = read(dir, "h.gltf", g.gltf());
  const Eigen::Affine3d world = Eigen::Translation3d(1, 2, 3) * Eigen::Scaling(0.001) * q *
                                Eigen::Scaling(Eigen::Vector3d(2, 3, 4));
  check_tetrahedron(nested, world, 1e-14);
  CHECK(workspan::volume(nested) == Approx(24e-9 / 6).epsilon(1e-6));

  // The same transform as a column-major matrix, and a GLB of it.
  Gltf matrix;
  const int position = matrix.positions(kTetrahedron);
  const int index = matrix.indices(kTetrahedronFaces);
  const int mesh = matrix.mesh({Gltf::primitive(position, index)});
  std::string entries;
  for (int c = 0; c < 4; ++c) {
    for (int r = 0; r < 4; ++r) {
      char number[32];
      std::snprintf(number, sizeof number, "%.17g", world.matrix()(r, c));
      entries += (entries.empty() ? "" : ", ") + std::string(number);
    }
  }
  matrix.node("\"mesh\": " + std::to_string(mesh) + ", \"matrix\": [" + entries + "]");
  check_tetrahedron(read(dir, "m.glb", matrix.glb()), world, 1e-14);
}

TEST_CASE("gltf: a mirroring transform turns the faces, so the mesh stays outward", "[io][gltf]") {
  ScratchDir dir;
  const TriangleMesh m = read(dir, "m.gltf", tetrahedron(", \"scale\": [-1, 1, 1]").gltf());
  CHECK(m.V(1, 0) == -1.0);
  CHECK(workspan::volume(m) == Approx(1.0 / 6.0));
  CHECK(workspan::check_mesh(m).ok());
  CHECK(m.F.row(0) == Eigen::RowVector3i(0, 1, 2));  // (0, 2, 1) turned
}

TEST_CASE("gltf: a mesh of two primitives, from a GLB's BIN chunk, is one closed mesh",
          "[io][gltf]") {
  // The unit cube: its 8 corners in one accessor, its 12 triangles in two index accessors.
  const std::vector<float> corners = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0,
                                      0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1};
  const std::vector<std::uint32_t> faces = {0, 3, 2, 0, 2, 1, 4, 5, 6, 4, 6, 7, 0, 1, 5, 0, 5, 4,
                                            2, 3, 7, 2, 7, 6, 1, 2, 6, 1, 6, 5, 0, 4, 7, 0, 7, 3};
  Gltf g;
  const int position = g.positions(corners);
  const int first = g.indices({faces.begin(), faces.begin() + 18});
  const int second = g.indices({faces.begin() + 18, faces.end()});
  g.mesh({Gltf::primitive(position, first), Gltf::primitive(position, second)});
  g.node("\"mesh\": 0, \"translation\": [0, 0, 1]");
  ScratchDir dir;
  const TriangleMesh glb = read(dir, "cube.glb", g.glb());  // no uri: the BIN chunk
  CHECK(glb.V.rows() == 8);
  CHECK(glb.F.rows() == 12);
  CHECK(workspan::volume(glb) == Approx(1.0));
  CHECK(workspan::check_mesh(glb).ok());
  CHECK(glb.V.col(2).minCoeff() == 1.0);
  const TriangleMesh gltf = read(dir, "cube.gltf", g.gltf());
  CHECK(workspan::test::same_bits(glb.V, gltf.V));
  CHECK(glb.F == gltf.F);
}

TEST_CASE("gltf: triangle strips and fans make outward triangles; points and lines no face",
          "[io][gltf]") {
  // A square pyramid: its base as a strip of 4 indices, its sides as a fan of 6 vertices
  // without indices, and beside it points and a line strip.
  Gltf g;
  const int base = g.positions({0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0});
  const int strip = g.indices({1, 0, 3, 2});
  const int sides = g.positions({0.5, 0.5, 1, 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 0, 0});
  const int points = g.positions({5, 5, 5, 6, 6, 6});
  const int line = g.positions({7, 0, 0, 8, 0, 0, 9, 0, 0});
  g.mesh({Gltf::primitive(base, strip, 5), Gltf::primitive(sides, -1, 6),
          Gltf::primitive(points, -1, 0), Gltf::primitive(line, -1, 3)});
  g.node("\"mesh\": 0");
  ScratchDir dir;
  const TriangleMesh m = read(dir, "pyramid.gltf", g.gltf());
  CHECK(m.F.rows() == 2 + 4);
  CHECK(m.V.rows() == 5 + 2 + 3);  // the points and the line's vertices are kept, unused
  CHECK(workspan::volume(m) == Approx(1.0 / 3.0));
  // A strip of 7 vertices without indices: 5 triangles, every one facing +z.
  Gltf long_strip;
  const int zigzag =
      long_strip.positions({0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0, 0, 2, 0, 1, 2, 0, 0, 3, 0});
  long_strip.mesh({Gltf::primitive(zigzag, -1, 5)});
  long_strip.node("\"mesh\": 0");
  const TriangleMesh s = read(dir, "strip.glb", long_strip.glb());
  REQUIRE(s.F.rows() == 5);
  for (Eigen::Index f = 0; f < s.F.rows(); ++f) {
    const Eigen::Vector3d a = s.V.row(s.F(f, 0)), b = s.V.row(s.F(f, 1)), c = s.V.row(s.F(f, 2));
    CHECK((b - a).cross(c - a).z() == Approx(1.0));
  }
}

TEST_CASE("gltf: sparse accessors substitute elements into zeros or into a buffer view",
          "[io][gltf]") {
  Gltf g;
  std::string indices, values;
  for (const std::uint8_t i : {1, 2, 3}) append_le(indices, i);
  for (const float c : {1.f, 0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f}) append_le(values, c);
  const int index_view = g.view(indices), value_view = g.view(values);
  const std::string sparse =
      ", \"sparse\": {\"count\": 3, \"indices\": {\"bufferView\": " + std::to_string(index_view) +
      ", \"componentType\": 5121}, \"values\": {\"bufferView\": " + std::to_string(value_view) +
      "}}";
  const int zeros =
      g.accessor("\"componentType\": 5126, \"count\": 4, \"type\": \"VEC3\"" + sparse);
  const int index = g.indices(kTetrahedronFaces);
  g.mesh({Gltf::primitive(zeros, index)});
  g.node("\"mesh\": 0");
  ScratchDir dir;
  check_tetrahedron(read(dir, "sparse.gltf", g.gltf()), Eigen::Affine3d::Identity(), 0);
  // The same substitutions over a view whose vertices 1 to 3 are wrong.
  std::string wrong;
  for (const float c : {0.f, 0.f, 0.f, 9.f, 9.f, 9.f, 9.f, 9.f, 9.f, 9.f, 9.f, 9.f})
    append_le(wrong, c);
  g.accessors[static_cast<std::size_t>(zeros)] =
      "{\"bufferView\": " + std::to_string(g.view(wrong)) +
      ", \"componentType\": 5126, \"count\": 4, \"type\": \"VEC3\"" + sparse + "}";
  check_tetrahedron(read(dir, "over.glb", g.glb()), Eigen::Affine3d::Identity(), 0);
}

TEST_CASE("gltf: morph targets at weights other than 0 are refused, at 0 read past", "[io][gltf]") {
  ScratchDir dir;
  // A tetrahedron with one morph target of its own positions: at weight 1 every vertex doubles,
  // which the reader does not apply (it read the tetrahedron, exit 0).
  const auto morphed = [](const std::string& mesh_weights, const std::string& node_weights) {
    Gltf g;
    const int position = g.positions(kTetrahedron);
    const int index = g.indices(kTetrahedronFaces);
    std::string prim = Gltf::primitive(position, index);
    prim.insert(prim.size() - 1,
                ", \"targets\": [{\"POSITION\": " + std::to_string(position) + "}]");
    g.meshes.push_back("{\"primitives\": [" + prim + "]" + mesh_weights + "}");
    g.node("\"mesh\": 0" + node_weights);
    return g.gltf();
  };
  CHECK_THAT(written_mesh_error(dir / "m.gltf", morphed(", \"weights\": [1]", "")),
             Contains("m.gltf:") &&
                 Contains("nodes[0] places meshes[0] with morph target weights other than 0") &&
                 Contains("apply the morph targets (shape keys) to the mesh before exporting it"));
  CHECK_THAT(written_mesh_error(dir / "n.gltf", morphed("", ", \"weights\": [0.5]")),
             Contains("with morph target weights other than 0"));
  // The node's weights win over the mesh's; weights of 0, or none, leave the mesh as it is.
  check_tetrahedron(read(dir, "z.gltf", morphed(", \"weights\": [1]", ", \"weights\": [0]")),
                    Eigen::Affine3d::Identity(), 0);
  check_tetrahedron(read(dir, "d.gltf", morphed("", "")), Eigen::Affine3d::Identity(), 0);
}

TEST_CASE("gltf: faults of nodes, scenes, sparse data and versions are named by position",
          "[io][gltf]") {
  ScratchDir dir;
  const auto error = [&](const std::string& name, const std::string& text) {
    return written_mesh_error(dir / name, text);
  };
  /// "line:column" of the first `needle` in `text`, moved `skip` bytes on.
  const auto position = [](const std::string& text, const std::string& needle,
                           std::size_t skip = 0) {
    const std::size_t at = text.find(needle);
    REQUIRE(at != std::string::npos);
    std::size_t line = 1, start = 0;
    for (std::size_t i = 0; i < at + skip; ++i) {
      if (text[i] == '\n') {
        ++line;
        start = i + 1;
      }
    }
    return std::to_string(line) + ":" + std::to_string(at + skip - start + 1);
  };
  const auto check = [&](const std::string& name, const std::string& text,
                         const std::string& needle, std::size_t skip, const std::string& words) {
    INFO(name);
    CHECK_THAT(error(name, text),
               Contains(name + ":" + position(text, needle, skip) + ": ") && Contains(words));
  };
  const std::string short_matrix = tetrahedron(", \"matrix\": [1, 0, 0]").gltf();
  check("matrix.gltf", short_matrix, "[1, 0, 0]", 0, "nodes[0].matrix is not an array of 16");
  const std::string both =
      tetrahedron(", \"matrix\": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1], \"scale\": [2, 2, 2]")
          .gltf();
  check("both.gltf", both, "[2, 2, 2]", 0, "both \"matrix\" and \"scale\"");
  const std::string rotation = tetrahedron(", \"rotation\": [0, 0, \"z\", 1]").gltf();
  check("rotation.gltf", rotation, "[0, 0, \"z\"", 0, "rotation is not an array of 4 numbers");
  // Of another length the quaternion formula shears and scales ([0.5, 0, 0, 0.5] squashed the
  // mesh to half its depth; [0, 0, 0, 0] was the identity).
  for (const std::string q : {"[0.5, 0, 0, 0.5]", "[0, 0, 0, 0]", "[0, 0, 0, 2]"}) {
    check("norm.gltf", tetrahedron(", \"rotation\": " + q).gltf(), q, 0,
          "nodes[0].rotation (x, y, z, w) has length ");
  }
  check("norm.gltf", tetrahedron(", \"rotation\": [0.5, 0, 0, 0.5]").gltf(), "[0.5", 0,
        "has length 0.707, not 1: glTF rotations are unit quaternions; divide it by its length");
  CHECK(error("unit.gltf", tetrahedron(", \"rotation\": [0.70710678, 0, 0, 0.70710678]").gltf())
            .empty());
  // A matrix's last row is not applied: a projective one was read as affine.
  check("row.gltf", tetrahedron(", \"matrix\": [1,0,0,0.5, 0,1,0,0, 0,0,1,0, 0,0,0,1]").gltf(),
        "[1,0,0,0.5", 0, "nodes[0].matrix has the last row (0.5, 0, 0, 1), not (0, 0, 0, 1)");
  check("w.gltf", tetrahedron(", \"matrix\": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,2]").gltf(),
        "[1,0,0,0,", 0, "glTF node matrices are affine");
  // A byteStride under the element size read each vertex from the bytes of two.
  Gltf narrow = tetrahedron();
  narrow.views[0].insert(narrow.views[0].size() - 1, ", \"byteStride\": 8");
  CHECK_THAT(error("stride.gltf", narrow.gltf()),
             Contains("accessors[0] has elements of 12 bytes in bufferViews[0], whose byteStride 8 "
                      "is smaller"));
  Gltf no_scene = tetrahedron();
  no_scene.scenes = "[]";
  std::string text = no_scene.gltf();
  text.replace(text.find("\"scene\": 0, "), 12, "");
  check("scene.gltf", text, "[]", 0, "no scene");
  // The fuzz finding of tests/fuzz/crashes/glb/: a strip of too few vertices.
  Gltf strip;
  strip.mesh({Gltf::primitive(strip.positions({0, 0, 0, 1, 0, 0}), -1, 5)});
  strip.node("\"mesh\": 0");
  check("strip.gltf", strip.gltf(), "\"POSITION\": 0", 12, "mode 5 needs at least 3");
  Gltf material = tetrahedron();
  material.meshes[0].insert(material.meshes[0].find("\"mode\""), "\"material\": 3, ");
  material.extra = "\"materials\": [{}],\n ";
  check("material.gltf", material.gltf(), "\"material\": 3", 12, "index into materials");
  Gltf sparse = tetrahedron();
  std::string index_bytes;
  append_le(index_bytes, std::uint8_t{4});
  const int view = sparse.view(index_bytes);
  sparse.accessors[0].insert(
      sparse.accessors[0].size() - 1,
      ", \"sparse\": {\"count\": 1, \"indices\": {\"bufferView\": " + std::to_string(view) +
          ", \"componentType\": 5121}, \"values\": {\"bufferView\": 0}}");
  check("sparse.gltf", sparse.gltf(), "{\"bufferView\": " + std::to_string(view), 0,
        "index 0 is 4, past the 4 elements of accessors[0]");
  // An accessor without a bufferView is zeros: a count past 2^24 would be gigabytes of them.
  Gltf zeros = tetrahedron();
  zeros.accessors[0] =
      "{\"componentType\": 5126, \"count\": 16777217, \"type\": \"VEC3\", \"sparse\": "
      "{\"count\": 1, \"indices\": {\"bufferView\": 1, \"componentType\": 5123}, "
      "\"values\": {\"bufferView\": 0}}}";
  check("zeros.gltf", zeros.gltf(), "16777217", 0,
        "has no \"bufferView\" and a count of 16777217, more than the 16777216");
  std::string old = tetrahedron().gltf();
  old.replace(old.find("\"2.0\""), 5, "\"1.0\"");
  check("old.gltf", old, "\"1.0\"", 0, "glTF 1.0 is not read");
  std::string glb1 = tetrahedron().glb();
  glb1[4] = 1;
  CHECK_THAT(error("old.glb", glb1), Contains("old.glb: byte 4: GLB version 1"));
}

TEST_CASE("gltf: nodes that place more than 2^25 vertices are refused before any is placed",
          "[io][gltf]") {
  // One mesh of 2^16 vertices in 513 nodes: a 1 MB file that would expand to 33,619,968
  // vertices (800 MB), past the 33,554,432 the reader places.
  Gltf g;
  std::vector<float> xyz(3 * 65536);
  for (std::size_t i = 0; i < xyz.size(); ++i) xyz[i] = static_cast<float>(i % 1000) * 1e-3f;
  g.mesh({Gltf::primitive(g.positions(xyz), g.indices({0, 1, 2}))});
  std::string children;
  for (int n = 1; n <= 513; ++n) {
    g.node("\"mesh\": 0");
    children += (n > 1 ? ", " : "") + std::to_string(n);
  }
  // node 0, the scene's, is their parent: the mesh nodes become 1..513
  g.nodes.insert(g.nodes.begin(), "{\"children\": [" + children + "]}");
  ScratchDir dir;
  CHECK_THAT(written_mesh_error(dir / "many.gltf", g.gltf()),
             Contains("the scene's nodes place 33619968 vertices, more than the 33554432") &&
                 Contains("use each mesh from fewer nodes"));
}

TEST_CASE("gltf: JSON syntax errors found by nlohmann-json name the offending byte", "[io][gltf]") {
  ScratchDir dir;
  const std::string good = tetrahedron().gltf();
  const auto error = [&](const std::string& name, const std::string& text) {
    return written_mesh_error(dir / name, text);
  };
  std::string control = good;
  control.insert(control.find("2.0"), "\t");
  CHECK_THAT(error("tab.gltf", control),
             Contains("tab.gltf:1:24: a control character inside a string"));
  std::string escape = good;
  escape.insert(escape.find("2.0"), "\\q");
  CHECK_THAT(error("escape.gltf", escape), Contains("escape.gltf:1:25: expected one of"));
  std::string colon = good;
  colon.replace(colon.find("\"asset\": "), 9, "\"asset\" ");
  CHECK_THAT(error("colon.gltf", colon),
             Contains("colon.gltf:1:10: expected ':' after a member name, found '{'"));
  std::string number = good;
  number.replace(number.find("\"scene\": 0"), 10, "\"scene\": 1e999");
  CHECK_THAT(error("number.gltf", number), Contains(":2:11: the number '1e999' is out of range"));
  std::string utf8 = good;
  utf8.insert(utf8.find("2.0"), "\xC3");
  CHECK_THAT(error("utf8.gltf", utf8),
             Contains("utf8.gltf:1:25: a string holds a byte that is not UTF-8"));
  CHECK_THAT(error("bom.gltf", "\xEF\xBB\xBF" + good),
             Contains("bom.gltf:1:1: the JSON starts with a byte order mark"));
  CHECK_THAT(error("nul.gltf", good + std::string(1, '\0') + "}"),
             Contains("unexpected text after the end of the JSON object"));
  CHECK_THAT(error("empty.gltf", " \n"), Contains("empty.gltf:2:1: the file holds no JSON"));
  CHECK_THAT(error("trailing.gltf", good + "{}"), Contains("unexpected text after the end"));
  // "scene": 0, "scene": 5 read scene 0 (the tree's lookups take the first).
  std::string twice = good;
  twice.replace(twice.find("\"scene\": 0"), 10, "\"scene\": 0, \"scene\": 5");
  CHECK_THAT(error("twice.gltf", twice),
             Contains("twice.gltf:") && Contains("member \"scene\" appears twice in one object"));
  CHECK_THAT(error("literal.gltf", "{\"asset\": tru}"),
             Contains("literal.gltf:1:11: expected a value, found a misspelt true, false or null"));
  // Millions of JSON values (a cube placed from 4 million nodes) grew the tree to 7.7 GB over
  // 38 s before the vertex count was refused: the count of values stops the parse first.
  std::string many = good;
  std::string zeros = "\"extras\": [0";
  for (int i = 0; i < (1 << 22); ++i) zeros += ",0";
  many.insert(many.find("\"scene\": 0"), zeros + "], ");
  CHECK_THAT(error("many.gltf", many), Contains("the JSON holds more than 4194304 values"));
}
