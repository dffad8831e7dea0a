// SPDX-License-Identifier: GPL-3.0-or-later
// The mesh readers' checks (io/mesh_check.h, io/gltf.h): files real exporters write pass them,
// and each malformed STL, glTF or GLB file is rejected with the position of its fault.
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <assimp/Exporter.hpp>
#include <assimp/Importer.hpp>
#include <catch2/catch.hpp>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "common/error.h"
#include "io/mesh_io.h"
#include "mesh/exact/measures.h"
#include "support/shapes.h"
#include "support/support.h"

using Catch::Matchers::Contains;
using workspan::TriangleMesh;
using workspan::test::append_le;
using workspan::test::base64;
using workspan::test::glb;
using workspan::test::ScratchDir;
using workspan::test::write_text;
using workspan::test::written_mesh_error;

namespace {

/// "line:column" (1-based) of the first `needle` in `text`, moved `skip` bytes on: the
/// position an error about that token must name.
std::string position_of(const std::string& text, const std::string& needle, std::size_t skip = 0) {
  const std::size_t at = text.find(needle);
  REQUIRE(at != std::string::npos);
  const std::size_t offset = at + skip;
  std::size_t line = 1, start = 0;
  for (std::size_t i = 0; i < offset; ++i) {
    if (text[i] == '\n') {
      ++line;
      start = i + 1;
    }
  }
  return std::to_string(line) + ":" + std::to_string(offset - start + 1);
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  REQUIRE(at != std::string::npos);
  return text.replace(at, from.size(), to);
}

/// The unit tetrahedron's buffer: 4 float positions (48 bytes), 12 uint16 indices (24 bytes).
std::string tetrahedron_bytes(std::uint16_t last_index = 3) {
  std::string out;
  for (const float c : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f})
    append_le(out, c);
  for (const std::uint16_t i : {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, static_cast<int>(last_index)})
    append_le(out, i);
  return out;
}

/// A glTF 2.0 document of the tetrahedron; `buffer` is the buffers entry.
std::string tetrahedron_gltf(const std::string& buffer) {
  return "{\n"
         "  \"asset\": {\"version\": \"2.0\"},\n"
         "  \"scene\": 0,\n"
         "  \"scenes\": [{\"nodes\": [0]}],\n"
         "  \"nodes\": [{\"mesh\": 0}],\n"
         "  \"meshes\": [{\"primitives\": [\n"
         "    {\"attributes\": {\"POSITION\": 0}, \"indices\": 1, \"mode\": 4}]}],\n"
         "  \"buffers\": [" +
         buffer +
         "],\n"
         "  \"bufferViews\": [{\"buffer\": 0, \"byteOffset\": 0, \"byteLength\": 48},\n"
         "                  {\"buffer\": 0, \"byteOffset\": 48, \"byteLength\": 24}],\n"
         "  \"accessors\": [\n"
         "    {\"bufferView\": 0, \"componentType\": 5126, \"count\": 4, \"type\": \"VEC3\"},\n"
         "    {\"bufferView\": 1, \"componentType\": 5123, \"count\": 12, \"type\": \"SCALAR\"}]\n"
         "}\n";
}

std::string embedded_gltf(const std::string& bytes = tetrahedron_bytes()) {
  return tetrahedron_gltf("{\"byteLength\": 72, \"uri\": \"data:application/octet-stream;base64," +
                          base64(bytes) + "\"}");
}

}  // namespace

TEST_CASE("mesh_check: files assimp's own exporters write pass and read back as the mesh",
          "[io][mesh]") {
  ScratchDir dir;
  const TriangleMesh sphere = workspan::shape_mesh(workspan::TestShape::Sphere, 16);
  workspan::write_mesh_ply(dir / "sphere.ply", sphere);
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile((dir / "sphere.ply").string(),
                                           aiProcess_JoinIdenticalVertices | aiProcess_Triangulate);
  REQUIRE(scene != nullptr);
  Assimp::Exporter exporter;
  for (const auto& [format, name] :
       {std::pair{"gltf2", "sphere.gltf"}, std::pair{"glb2", "sphere.glb"},
        std::pair{"stl", "sphere.stl"}, std::pair{"stlb", "sphere_b.stl"},
        std::pair{"obj", "sphere.obj"}}) {
    INFO(format);
    REQUIRE(exporter.Export(scene, format, (dir / name).string()) == AI_SUCCESS);
    const TriangleMesh m = workspan::read_mesh(dir / name);
    CHECK(m.V.rows() == sphere.V.rows());
    CHECK(m.F.rows() == sphere.F.rows());
    CHECK(workspan::volume(m) == Approx(workspan::volume(sphere)).epsilon(1e-6));
    CHECK(workspan::check_mesh(m).ok());
  }
}

TEST_CASE("mesh_check: hand-built glTF and GLB tetrahedra are read", "[io][mesh]") {
  ScratchDir dir;
  write_text(dir / "t.gltf", embedded_gltf());
  write_text(dir / "t.glb", glb(tetrahedron_gltf("{\"byteLength\": 72}"), tetrahedron_bytes()));
  for (const char* name : {"t.gltf", "t.glb"}) {
    INFO(name);
    const TriangleMesh m = workspan::read_mesh(dir / name);
    CHECK(m.F.rows() == 4);
    CHECK(workspan::volume(m) == Approx(1.0 / 6.0));
  }
}

TEST_CASE("mesh_check: malformed ASCII and binary STL files name the line and column or byte",
          "[io][mesh]") {
  ScratchDir dir;
  const std::string good =
      "solid t\n"
      "facet normal 0 0 -1\n outer loop\n  vertex 0 0 0\n  vertex 0 1 0\n  vertex 1 0 0\n"
      " endloop\nendfacet\n"
      "endsolid t\n";
  const auto error = [&](const std::string& name, const std::string& text) {
    return written_mesh_error(dir / name, text);
  };
  CHECK_THAT(error("number.stl", replaced(good, "vertex 0 1 0", "vertex 0 y 0")),
             Contains("number.stl:5:12") && Contains("'y'") && Contains("vertex 2 of facet 1"));
  CHECK_THAT(error("keyword.stl", replaced(good, "outer loop", "outer lop")),
             Contains("keyword.stl:3:8") && Contains("'lop'"));
  CHECK_THAT(error("four.stl", replaced(good, " endloop", "  vertex 1 1 0\n endloop")),
             Contains("four.stl:7:3") && Contains("more than three vertices"));
  CHECK_THAT(error("cut.stl", good.substr(0, good.find("  vertex 1 0 0"))),
             Contains("cut.stl:") && Contains("ends before 'vertex'"));
  CHECK_THAT(error("noend.stl", good.substr(0, good.find("endsolid"))),
             Contains("ends before 'endsolid'"));
  // Binary: 80-byte header, a little-endian triangle count, 50 bytes a triangle.
  std::string binary(80, ' ');
  append_le(binary, std::uint32_t{2});
  binary += std::string(50, '\0');  // one triangle where two are declared
  CHECK_THAT(error("short.stl", binary),
             Contains("short.stl: byte 80") && Contains("declares 2 triangles"));
  CHECK_THAT(error("tiny.stl", "abc"), Contains("tiny.stl: byte 3"));
}

TEST_CASE("mesh_check: malformed glTF files name the line and column of the fault", "[io][mesh]") {
  ScratchDir dir;
  const std::string good = embedded_gltf();
  struct Case {
    std::string name, text, position, words;
  };
  std::vector<Case> cases;
  const auto add = [&](std::string name, std::string text, const std::string& needle,
                       std::size_t skip, std::string words) {
    const std::string position = position_of(text, needle, skip);
    cases.push_back({std::move(name), std::move(text), position, std::move(words)});
  };
  {
    const std::string t = replaced(good, "\"mode\": 4}", "\"mode\": 4,}");
    add("comma.gltf", t, "4,}", 2, "expected a quoted member name");
  }
  {
    const std::string t = good.substr(0, good.find("\"bufferViews\"") + 5);
    add("cut.gltf", t, t, t.size(), "ends early");  // at the end of the text
  }
  {
    const std::string t = replaced(good, "\"POSITION\": 0", "\"POSITION\": 7");
    add("accessor.gltf", t, "\"POSITION\": 7", 12, "index into accessors");
  }
  {
    const std::string t = replaced(good, "\"count\": 4", "\"count\": 400");
    add("count.gltf", t, "\"count\": 400", 9, "needs 4800 bytes of bufferViews[0]");
  }
  {
    const std::string t = replaced(good, "\"byteOffset\": 48, \"byteLength\": 24",
                                   "\"byteOffset\": 48, \"byteLength\": 2400");
    add("view.gltf", t, "\"byteLength\": 2400", 14, "bufferViews[1] spans bytes 48 to 2448");
  }
  {
    const std::string t = replaced(good, "\"VEC3\"", "\"VEC2\"");
    add("type.gltf", t, "\"VEC2\"", 0, "needs VEC3 of floats");
  }
  {
    const std::string t = embedded_gltf(tetrahedron_bytes(99));
    add("index.gltf", t, "\"indices\": 1", 11, "index 11 is 99, past the 4 vertices");
  }
  {
    const std::string t = replaced(good, "\"byteLength\": 72, \"uri\": \"data:",
                                   "\"byteLength\": 72, \"uri\": \"missing.bin\", \"x\": \"");
    add("uri.gltf", t, "\"missing.bin\"", 0, "does not exist");
  }
  {
    const std::string t =
        replaced(good, "\"nodes\": [{\"mesh\": 0}]",
                 "\"nodes\": [{\"mesh\": 0, \"children\": [1]}, {\"children\": [0]}]");
    add("cycle.gltf", t, "{\"mesh\": 0, \"children\"", 0, "its own ancestor");
  }
  {
    const std::string t = replaced(good, "\"version\": \"2.0\"", "\"version\": \"3.0\"");
    add("version.gltf", t, "\"3.0\"", 0, "not supported");
  }
  {
    const std::string t = replaced(good, "{\"bufferView\": 1, ", "{");
    add("noview.gltf", t, "{\"componentType\": 5123", 0, "has no \"bufferView\"");
  }
  {
    const std::string t = replaced(good, "application/octet-stream", "text/plain");
    add("media.gltf", t, "\"data:text", 0, "data URI of type 'text/plain'");
  }
  add("deep.gltf", std::string(300, '['), "[", 257, "nested more than 256 levels");
  for (const Case& c : cases) {
    INFO(c.name);
    CHECK_THAT(written_mesh_error(dir / c.name, c.text),
               Contains(c.name + ":" + c.position + ": ") && Contains(c.words));
  }
}

TEST_CASE("mesh_check: malformed GLB files name the byte, or the line and column in the JSON",
          "[io][mesh]") {
  ScratchDir dir;
  const std::string json = tetrahedron_gltf("{\"byteLength\": 72}");
  const std::string good = glb(json, tetrahedron_bytes());
  const auto error = [&](const std::string& name, const std::string& bytes) {
    return written_mesh_error(dir / name, bytes);
  };
  CHECK_THAT(error("cut.glb", good.substr(0, 40)),
             Contains("cut.glb: byte 8") && Contains("truncated"));
  CHECK_THAT(error("magic.glb", "glTX" + good.substr(4)), Contains("magic.glb: byte 0"));
  const std::string bad_json = replaced(json, "\"count\": 4", "\"count\": 400");
  CHECK_THAT(error("json.glb", glb(bad_json, tetrahedron_bytes())),
             Contains("json.glb: JSON chunk " + position_of(bad_json, "\"count\": 400", 9)));
  CHECK_THAT(error("bin.glb", glb(json, tetrahedron_bytes().substr(0, 40))),
             Contains("buffers[0] declares 72 bytes but its data holds 40"));
}
