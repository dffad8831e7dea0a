// SPDX-License-Identifier: GPL-3.0-or-later
// Readers under hostile input (the hostile-input campaign's reader findings): data past a PLY
// file's element counts, ascii PLY values their declared type cannot hold, PLY faces of fewer
// than 3 corners and PLY versions other than 1.0; glTF files that require an extension the
// reader does not implement, and buffer URIs that name something other than a regular file;
// a mapping file with text after its JSON. Each was read as something else, or named wrongly.
#include <catch2/catch.hpp>

#include <sys/stat.h>
#include <unistd.h>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "common/error.h"
#include "io/mesh_io.h"
#include "io/points.h"
#include "mapping/mapping_file.h"
#include "support/support.h"
#include "tps/spline.h"

using Catch::Matchers::Contains;
using workspan::test::append_le;
using workspan::test::error_of;
using workspan::test::point_error;
using workspan::test::ScratchDir;
using workspan::test::write_text;

namespace {

std::string mesh_error(const std::filesystem::path& p) {
  return error_of([&] { workspan::read_mesh(p); });
}

/// An ascii PLY point file of `vertices` vertices with float x, y, z (header lines 1 to 7).
std::string ascii_points_header(int vertices) {
  return "ply\nformat ascii 1.0\nelement vertex " + std::to_string(vertices) +
         "\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
}

/// A binary little-endian PLY header of `vertices` float x, y, z vertices.
std::string binary_points_header(int vertices) {
  return "ply\nformat binary_little_endian 1.0\nelement vertex " + std::to_string(vertices) +
         "\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
}

/// The unit tetrahedron as an ascii PLY mesh (vertices on lines 10-13, faces on 14-17),
/// followed by `tail`.
std::string tetrahedron_ply(int faces, const std::string& face_lines,
                            const std::string& tail = "") {
  return "ply\nformat ascii 1.0\nelement vertex 4\nproperty double x\nproperty double y\n"
         "property double z\nelement face " +
         std::to_string(faces) +
         "\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n" +
         face_lines + tail;
}

const std::string kTetrahedronFaces = "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";

/// The tetrahedron as a binary little-endian PLY mesh whose face lists are `faces`.
std::string tetrahedron_binary_ply(const std::vector<std::vector<std::int32_t>>& faces) {
  std::string out =
      "ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty double x\n"
      "property double y\nproperty double z\nelement face " +
      std::to_string(faces.size()) + "\nproperty list uchar int vertex_indices\nend_header\n";
  const double v[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
  for (const double c : v) append_le(out, c);
  for (const auto& f : faces) {
    append_le(out, static_cast<std::uint8_t>(f.size()));
    for (const std::int32_t i : f) append_le(out, i);
  }
  return out;
}

const std::vector<std::vector<std::int32_t>> kTetrahedronLists = {
    {0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};

/// A glTF 2.0 file of the unit tetrahedron: its buffer `buffer` (the members of buffers[0]),
/// `extra` top-level members (each followed by ',').
std::string tetrahedron_gltf(const std::string& buffer, const std::string& extra = "") {
  return "{\"asset\": {\"version\": \"2.0\"},\n" + extra +
         "\"scene\": 0, \"scenes\": [{\"nodes\": [0]}], \"nodes\": [{\"mesh\": 0}],\n"
         "\"meshes\": [{\"primitives\": [{\"attributes\": {\"POSITION\": 0}, \"indices\": 1}]}],\n"
         "\"buffers\": [" +
         buffer +
         "],\n"
         "\"bufferViews\": [{\"buffer\": 0, \"byteLength\": 48}, "
         "{\"buffer\": 0, \"byteOffset\": 48, \"byteLength\": 24}],\n"
         "\"accessors\": [{\"bufferView\": 0, \"componentType\": 5126, \"count\": 4, "
         "\"type\": \"VEC3\"}, {\"bufferView\": 1, \"componentType\": 5123, \"count\": 12, "
         "\"type\": \"SCALAR\"}]\n}\n";
}

/// The tetrahedron's buffer: 4 float positions, then 12 unsigned short indices.
std::string tetrahedron_bin() {
  std::string bin;
  for (const float c : {0.F, 0.F, 0.F, 1.F, 0.F, 0.F, 0.F, 1.F, 0.F, 0.F, 0.F, 1.F})
    append_le(bin, c);
  for (const std::uint16_t i : {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3}) append_le(bin, i);
  return bin;
}

std::string embedded_buffer() {
  return "{\"byteLength\": 72, \"uri\": \"data:application/octet-stream;base64," +
         workspan::test::base64(tetrahedron_bin()) + "\"}";
}

}  // namespace

TEST_CASE("hostile io: ascii PLY data past the element counts is refused with its line",
          "[io][hostile]") {
  ScratchDir dir;
  // element vertex 2 and three vertex lines: the third was dropped unsaid.
  write_text(dir / "three.ply", ascii_points_header(2) + "1 0 0\n1 1 1\n2 2 2\n");
  CHECK_THAT(point_error(dir / "three.ply"),
             Contains("three.ply:10:1: data after the last element") &&
                 Contains("(vertex, 2 instances)") && Contains("element counts"));
  // After other elements too: the point reader reads the file to its end.
  write_text(dir / "after_faces.ply", tetrahedron_ply(4, kTetrahedronFaces, "\n  3 1 2 0\n"));
  CHECK_THAT(point_error(dir / "after_faces.ply"),
             Contains("after_faces.ply:19:1: data after") && Contains("(face, 4 instances)"));
  // The mesh reader refuses the same file, at the same place.
  CHECK_THAT(mesh_error(dir / "after_faces.ply"), Contains("after_faces.ply:19:1: data after"));
  // Any token, not only numbers.
  write_text(dir / "word.ply", ascii_points_header(1) + "1 2 3\nend\n");
  CHECK_THAT(point_error(dir / "word.ply"), Contains("word.ply:9:1: data after"));

  // Blank lines and blanks at the end stay fine, and read the declared vertices.
  write_text(dir / "blank.ply", ascii_points_header(2) + "1 0 0\n1 1 1\n\n \t \r\n\n");
  const workspan::PointSet s = workspan::read_point_file(dir / "blank.ply");
  CHECK(s.positions.rows() == 2);
  CHECK(s.positions(1, 2) == 1.0);
  write_text(dir / "blank_mesh.ply", tetrahedron_ply(4, kTetrahedronFaces, "\n\n"));
  CHECK(workspan::read_mesh(dir / "blank_mesh.ply").F.rows() == 4);
}

TEST_CASE("hostile io: binary PLY bytes past the element counts are refused with their byte",
          "[io][hostile]") {
  ScratchDir dir;
  const std::string header = binary_points_header(2);
  std::string body;
  for (int k = 0; k < 9; ++k) append_le(body, static_cast<float>(k));  // 3 vertices, 2 declared
  write_text(dir / "three.ply", header + body);
  const std::string end = std::to_string(header.size() + 24);
  CHECK_THAT(point_error(dir / "three.ply"),
             Contains("three.ply': byte " + end + ": 12 bytes after the last element") &&
                 Contains("(vertex, 2 instances)"));
  // A single byte (a line end after the data) is refused as well.
  write_text(dir / "newline.ply", header + body.substr(0, 24) + "\n");
  CHECK_THAT(point_error(dir / "newline.ply"), Contains("byte " + end + ": 1 byte after"));
  // Exactly the declared bytes read.
  write_text(dir / "exact.ply", header + body.substr(0, 24));
  CHECK(workspan::read_point_file(dir / "exact.ply").positions(1, 0) == 3.0);

  // The mesh reader: a face more than the header declares.
  std::vector<std::vector<std::int32_t>> five = kTetrahedronLists;
  five.push_back({1, 2, 3});
  std::string mesh = tetrahedron_binary_ply(five);
  // Declare 4 faces: the fifth is past the counts.
  const std::size_t count_at = mesh.find("element face 5");
  REQUIRE(count_at != std::string::npos);
  mesh[count_at + std::string("element face ").size()] = '4';
  write_text(dir / "five.ply", mesh);
  CHECK_THAT(mesh_error(dir / "five.ply"),
             Contains("five.ply': byte " + std::to_string(mesh.size() - 13) + ": 13 bytes after") &&
                 Contains("(face, 4 instances)"));
  CHECK_THAT(point_error(dir / "five.ply"), Contains("13 bytes after"));
  write_text(dir / "four.ply", tetrahedron_binary_ply(kTetrahedronLists));
  CHECK(workspan::read_mesh(dir / "four.ply").F.rows() == 4);
}

TEST_CASE("hostile io: an ascii PLY point value must be one its declared type holds",
          "[io][hostile]") {
  ScratchDir dir;
  // float 1e39 (the mesh reader refuses it too), past float's largest value.
  write_text(dir / "big.ply", ascii_points_header(2) + "0 1e39 0\n1 1 1\n");
  CHECK_THAT(point_error(dir / "big.ply"),
             Contains("big.ply:8:2: '1e39' (property 'y' of vertex 1) is beyond the range of its "
                      "type float"));
  CHECK_THAT(mesh_error(dir / "big.ply"), Contains("big.ply:8:2:"));
  write_text(dir / "big2.ply", ascii_points_header(1) + "0 0 -3.4028236e38\n");
  CHECK_THAT(point_error(dir / "big2.ply"), Contains("big2.ply:8:3:") && Contains("float"));

  const std::string typed =
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty double x\nproperty double y\n"
      "property double z\nproperty uchar u\nproperty char c\nproperty int i\nproperty ushort s\n"
      "end_header\n0 0 0 ";
  const auto typed_error = [&](const std::string& name, const std::string& values) {
    write_text(dir / name, typed + values + "\n");
    return point_error(dir / name);
  };
  CHECK_THAT(typed_error("u300.ply", "300 0 0 0"),
             Contains("u300.ply:12:4: '300' (property 'u' of vertex 1) is beyond the range of its "
                      "type uchar (0 to 255)"));
  CHECK_THAT(typed_error("u-1.ply", "-1 0 0 0"), Contains("u-1.ply:12:4:") && Contains("uchar"));
  CHECK_THAT(typed_error("c-129.ply", "0 -129 0 0"),
             Contains("c-129.ply:12:5:") && Contains("type char (-128 to 127)"));
  CHECK_THAT(typed_error("i1.5.ply", "0 0 1.5 0"),
             Contains("i1.5.ply:12:6: '1.5' (property 'i' of vertex 1) is not a whole number"));
  CHECK_THAT(typed_error("i1e2.ply", "0 0 1e2 0"),
             Contains("i1e2.ply:12:6:") && Contains("no point or exponent"));
  CHECK_THAT(typed_error("i2e31.ply", "0 0 2147483648 0"),
             Contains("i2e31.ply:12:6:") && Contains("beyond the range"));
  CHECK_THAT(typed_error("s.ply", "0 0 0 65536"), Contains("s.ply:12:7:"));
  CHECK_THAT(typed_error("x.ply", "0 0 0 0x10"), Contains("x.ply:12:7:"));

  // The ends of each range are read, and a float keeps every digit written.
  write_text(dir / "edges.ply", typed + "255 -128 -2147483648 +65535\n");
  const workspan::PointSet e = workspan::read_point_file(dir / "edges.ply");
  REQUIRE(e.extra.cols() == 4);
  CHECK(e.extra(0, 0) == 255);
  CHECK(e.extra(0, 1) == -128);
  CHECK(e.extra(0, 2) == -2147483648.0);
  CHECK(e.extra(0, 3) == 65535);
  write_text(dir / "floats.ply", ascii_points_header(2) +
                                     "0.1 3.4028235e38 -3.4028235e38\n"
                                     "1e-50 0 -0\n");
  const workspan::PointSet f = workspan::read_point_file(dir / "floats.ply");
  CHECK(f.positions(0, 0) == 0.1);  // not 0.1f
  CHECK(f.positions(0, 1) == 3.4028235e38);
  CHECK(f.positions(1, 0) == 1e-50);
  // A double holds what a float does not.
  write_text(dir / "double.ply",
             "ply\nformat ascii 1.0\nelement vertex 1\nproperty double x\nproperty double y\n"
             "property double z\nend_header\n1e300 0 0\n");
  CHECK(workspan::read_point_file(dir / "double.ply").positions(0, 0) == 1e300);
}

TEST_CASE("hostile io: a PLY face of fewer than 3 corners is refused, as OFF and OBJ do",
          "[io][hostile]") {
  ScratchDir dir;
  for (const std::string& face : {std::string("0"), std::string("1 2"), std::string("2 1 2")}) {
    const std::string corners = face.substr(0, 1);
    const std::string name = "c" + corners + ".ply";
    write_text(dir / name, tetrahedron_ply(5, kTetrahedronFaces + face + "\n"));
    CHECK_THAT(mesh_error(dir / name), Contains(name + ":18:1: face 5 lists " + corners +
                                                (corners == "1" ? " corner" : " corners")) &&
                                           Contains("at least 3"));
  }
  std::vector<std::vector<std::int32_t>> lists = kTetrahedronLists;
  lists.insert(lists.begin() + 1, {0, 1});
  const std::string two = tetrahedron_binary_ply(lists);
  write_text(dir / "two.ply", two);
  // The second face's count: after the header, 4 doubles x 3 and the first face (1 + 12 bytes).
  const std::size_t at = two.find("end_header\n") + 11 + 96 + 13;
  CHECK_THAT(mesh_error(dir / "two.ply"), Contains("two.ply': byte " + std::to_string(at) +
                                                   " (face 2, list 'vertex_indices'): "
                                                   "face 2 lists 2 corners"));
  // The point path refuses it too (docs/file-formats.md: both paths refuse what a PLY file
  // cannot mean; it read the vertices of this file until the third hostile campaign).
  CHECK_THAT(workspan::test::point_error(dir / "two.ply"),
             Contains("two.ply': byte " + std::to_string(at) +
                      " (face 2, list 'vertex_indices'): face 2 lists 2 corners"));
}

TEST_CASE("hostile io: a PLY version other than 1.0 is refused", "[io][hostile]") {
  ScratchDir dir;
  write_text(dir / "v2.ply",
             "ply\nformat ascii 2.0\nelement vertex 1\nproperty float x\nproperty float y\n"
             "property float z\nend_header\n1 2 3\n");
  CHECK_THAT(point_error(dir / "v2.ply"), Contains("v2.ply:2: PLY version '2.0'"));
  CHECK_THAT(mesh_error(dir / "v2.ply"), Contains("v2.ply:2: PLY version '2.0'"));
  std::string body;
  for (int k = 0; k < 3; ++k) append_le(body, 1.0F);
  write_text(dir / "v11.ply",
             "ply\nformat binary_little_endian 1.1\nelement vertex 1\nproperty float x\n"
             "property float y\nproperty float z\nend_header\n" +
                 body);
  CHECK_THAT(point_error(dir / "v11.ply"), Contains("v11.ply:2: PLY version '1.1'"));
}

TEST_CASE("hostile io: a glTF file requiring an extension the reader lacks is refused",
          "[io][hostile]") {
  ScratchDir dir;
  // Two instances of EXT_mesh_gpu_instancing were read as one tetrahedron.
  const std::string instancing =
      "\"extensionsUsed\": [\"EXT_mesh_gpu_instancing\"],\n"
      "\"extensionsRequired\": [\"EXT_mesh_gpu_instancing\"],\n";
  write_text(dir / "i.gltf", tetrahedron_gltf(embedded_buffer(), instancing));
  CHECK_THAT(mesh_error(dir / "i.gltf"),
             Contains("i.gltf:3:24: the file requires the extension 'EXT_mesh_gpu_instancing'") &&
                 Contains("does not implement"));
  // In a GLB, at its place in the JSON chunk; the first unknown name is the one named.
  const std::string draco =
      "\"extensionsRequired\": [\"KHR_materials_unlit\", \"KHR_draco_mesh_compression\"],\n";
  write_text(dir / "d.glb", workspan::test::glb(tetrahedron_gltf("{\"byteLength\": 72}", draco),
                                                tetrahedron_bin()));
  CHECK_THAT(mesh_error(dir / "d.glb"),
             Contains("d.glb: JSON chunk 2:47: the file requires the extension "
                      "'KHR_draco_mesh_compression'") &&
                 Contains("without mesh compression"));
  write_text(dir / "bad.gltf",
             tetrahedron_gltf(embedded_buffer(), "\"extensionsRequired\": \"EXT_x\",\n"));
  CHECK_THAT(mesh_error(dir / "bad.gltf"), Contains("bad.gltf:2:23:") && Contains("not an array"));
  // An extension of appearance only leaves the triangles as they are: read.
  write_text(dir / "unlit.gltf",
             tetrahedron_gltf(embedded_buffer(),
                              "\"extensionsRequired\": [\"KHR_materials_unlit\", "
                              "\"KHR_texture_transform\"],\n"));
  CHECK(workspan::read_mesh(dir / "unlit.gltf").F.rows() == 4);
}

TEST_CASE("hostile io: a glTF buffer uri naming a FIFO, a folder or a device says what it is",
          "[io][hostile]") {
  ScratchDir dir;
  const std::string external = "{\"byteLength\": 72, \"uri\": \"t.bin\"}";
  write_text(dir / "t.gltf", tetrahedron_gltf(external));
  const std::string named = "t.gltf:4:39: buffers[0].uri names '" + (dir / "t.bin").string() + "'";
  CHECK_THAT(mesh_error(dir / "t.gltf"), Contains(named + ", which does not exist"));
  REQUIRE(::mkfifo((dir / "t.bin").c_str(), 0600) == 0);
  CHECK_THAT(mesh_error(dir / "t.gltf"),
             Contains(named + ", which is a FIFO, not a regular file") && Contains("regular .bin"));
  std::filesystem::remove(dir / "t.bin");
  std::filesystem::create_directory(dir / "t.bin");
  CHECK_THAT(mesh_error(dir / "t.gltf"), Contains(named + ", which is a folder"));
  std::filesystem::remove(dir / "t.bin");
  std::filesystem::create_symlink("/dev/zero", dir / "t.bin");
  CHECK_THAT(mesh_error(dir / "t.gltf"), Contains(named + ", which is a character device"));
  std::filesystem::remove(dir / "t.bin");
  std::filesystem::create_symlink("t.bin", dir / "t.bin");  // a loop
  CHECK_THAT(mesh_error(dir / "t.gltf"), Contains(named + ", which cannot be reached"));
  std::filesystem::remove(dir / "t.bin");
  write_text(dir / "t.bin", tetrahedron_bin());
  CHECK(workspan::read_mesh(dir / "t.gltf").F.rows() == 4);
  // A NUL ends the name where the system reads it: each of these read t.bin (hostile pass 10).
  for (const std::string uri : {"t.bin\\u0000x", "t.bin\\u0000", "t.bin%00.other"}) {
    INFO(uri);
    write_text(dir / "nul.gltf",
               tetrahedron_gltf("{\"byteLength\": 72, \"uri\": \"" + uri + "\"}"));
    CHECK_THAT(mesh_error(dir / "nul.gltf"),
               Contains("nul.gltf:4:39: buffers[0].uri holds a NUL character (\\u0000 or %00), "
                        "which no file name can; name the .bin file beside the .gltf"));
  }
}

TEST_CASE("hostile io: a CSV value past a double's range says which way it is past",
          "[io][hostile]") {
  ScratchDir dir;
  const auto csv_error = [&](const std::string& name, const std::string& value) {
    write_text(dir / name, "x,y,z\n0,0,0\n0," + value + ",0\n");
    return point_error(dir / name);
  };
  CHECK_THAT(
      csv_error("u.csv", "1e-99999"),
      Contains("u.csv:3:2: '1e-99999' in column 'y' underflows") && Contains("smallest double"));
  CHECK_THAT(csv_error("n.csv", "-2e-324"), Contains("n.csv:3:2:") && Contains("underflows"));
  CHECK_THAT(csv_error("o.csv", "1e99999"),
             Contains("o.csv:3:2: '1e99999' in column 'y' is beyond the range of a double"));
  CHECK_THAT(csv_error("nan.csv", "nan"), Contains("'nan' in column 'y' is not a finite number"));
  CHECK_THAT(csv_error("hex.csv", "0x10"), Contains("'0x10' in column 'y' is not a finite number"));
  // The smallest subnormal double, and 0 written with any exponent, read.
  write_text(dir / "small.csv", "x,y,z\n4.9e-324,0e-99999,-0\n");
  const workspan::PointSet s = workspan::read_point_file(dir / "small.csv");
  CHECK(s.positions(0, 0) == 4.9e-324);
  CHECK(s.positions(0, 1) == 0.0);
}

TEST_CASE("hostile io: every reader says a value underflows, as the CSV reader does",
          "[io][hostile]") {
  ScratchDir dir;
  const std::string tiny = "1e-99999";
  const auto underflows = [&](const std::string& error, const std::string& where) {
    INFO(error);
    CHECK_THAT(error, Contains(where) && Contains("'" + tiny + "'") && Contains("underflows"));
  };
  write_text(dir / "u.xyz", "0 0 0\n1 0 0\n0 " + tiny + " 1\n");
  underflows(point_error(dir / "u.xyz"), "u.xyz:3:2:");
  write_text(dir / "u.ply", ascii_points_header(2) + "0 0 0\n0 " + tiny + " 1\n");
  underflows(point_error(dir / "u.ply"), "u.ply:9:2:");
  write_text(dir / "u.pcd",
             "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\n"
             "HEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\n0 0 0\n0 " +
                 tiny + " 1\n");
  underflows(point_error(dir / "u.pcd"), "u.pcd:12:2:");
  // Meshes: the tetrahedron's last vertex at z = 1e-99999 (the PLY mesh reader read it as 0).
  std::string ply = tetrahedron_ply(4, kTetrahedronFaces);
  ply.replace(ply.rfind("0 0 1\n"), 6, "0 0 " + tiny + "\n");
  write_text(dir / "t.ply", ply);
  underflows(mesh_error(dir / "t.ply"), "t.ply:13:3:");
  ply.replace(ply.find(tiny), tiny.size(), "1e99999");
  write_text(dir / "big.ply", ply);
  CHECK_THAT(mesh_error(dir / "big.ply"),
             Contains("big.ply:13:3: '1e99999'") && Contains("beyond the range of a double"));
  write_text(dir / "t.off", "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 " + tiny +
                                "\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n");
  underflows(mesh_error(dir / "t.off"), "t.off:6:");
  write_text(dir / "t.obj",
             "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 " + tiny + "\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n");
  underflows(mesh_error(dir / "t.obj"), "t.obj:4:");
}

TEST_CASE("hostile io: a mapping file with text after its JSON names where the text starts",
          "[io][hostile]") {
  Eigen::MatrixX3d S(5, 3);
  S << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 1, 1;
  const std::string json = workspan::mapping_json(workspan::fit_tps(S, S));
  std::size_t lines = 0;
  for (const char c : json) lines += c == '\n' ? 1 : 0;
  REQUIRE(json.back() == '\n');
  // printf '}' >> map.json: the brace is on the line after the JSON's last one.
  const std::string closing = json + "}";
  CHECK_THAT(error_of([&] { workspan::parse_map(closing, "map.json"); }),
             Contains("map.json:" + std::to_string(lines + 1) +
                      ":1: text after the end of the JSON value") &&
                 !Contains("truncated"));
  const std::string words = json + "\n  and more";
  CHECK_THAT(error_of([&] { workspan::parse_mapping(words, "m.json"); }),
             Contains("m.json:" + std::to_string(lines + 2) + ":3: text after"));
  CHECK_THAT(error_of([&] { workspan::parse_map("{\"a\": [1, \"}\"]} x", "s.json"); }),
             Contains("s.json:1:17: text after"));
  // Cut short, it is still truncated; blanks after the JSON are fine.
  CHECK_THAT(error_of([&] { workspan::parse_map(json.substr(0, json.size() / 2), "t.json"); }),
             Contains("truncated"));
  CHECK(error_of([&] { workspan::parse_map(json + " \n\t\n", "b.json"); }).empty());
}

TEST_CASE("hostile io: a mapping file of more than 2^24 JSON values is refused as it is parsed",
          "[io][hostile]") {
  Eigen::MatrixX3d S(5, 3);
  S << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 1, 1;
  const std::string json = workspan::mapping_json(workspan::fit_tps(S, S));
  // A member the reader ignores, of 2^24 numbers: with the object, the array and the map's own
  // values past the limit. A 1 GiB file of such values grew the tree past the machine's memory
  // (2^25 of them: 1.7 GB and 10 s) before anything was checked.
  std::string many = json.substr(0, json.rfind('}')) + ", \"extra\": [0";
  many.reserve(many.size() + 2 * (std::size_t{1} << 24) + 4);
  for (std::size_t i = 1; i < (std::size_t{1} << 24); ++i) many += ",0";
  many += "]}";
  CHECK_THAT(error_of([&] { workspan::parse_map(many, "many.json"); }),
             Contains("many.json: the JSON holds more than 16777216 values (objects, arrays, "
                      "numbers, strings) outside its slave boundary, more than a mapping of "
                      "10^6 landmarks holds (1.6e7); write the mapping file again"));
  // The slave boundary a map carries is counted apart, to 2^26 values (an object of about 10
  // million faces): `map --slave-boundary` of 4 million triangles writes 2.4e7, which the map's
  // own limit refused. The same values there pass the count: the map reads, and the boundary
  // is refused as no mesh.
  const std::size_t at = many.rfind("\"extra\"");
  std::string boundary = many;
  boundary.replace(at, 7, "\"slave_boundary\"");
  CHECK(error_of([&] { workspan::parse_map(boundary, "b.json"); }).empty());
  CHECK_THAT(error_of([&] { workspan::parse_mapping_boundary(boundary, "b.json"); }),
             Contains("b.json") && Contains("\"slave_boundary\" must be an object"));
  // The map alone still reads.
  CHECK(error_of([&] { workspan::parse_map(json, "m.json"); }).empty());
}

TEST_CASE("hostile io: a mapping file with a NUL byte or a member named twice is refused",
          "[io][hostile]") {
  Eigen::MatrixX3d S(5, 3);
  S << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 1, 1;
  const std::string json = workspan::mapping_json(workspan::fit_tps(S, S));
  REQUIRE(error_of([&] { workspan::parse_map(json, "m.json"); }).empty());
  // nlohmann stops at a NUL byte: the map and anything after one was read as the map alone.
  const std::string nul = json + std::string(1, '\0') + "garbage";
  CHECK_THAT(error_of([&] { workspan::parse_map(nul, "n.json"); }),
             Contains("n.json:") && Contains(": a NUL byte (byte " + std::to_string(json.size())));
  CHECK_THAT(error_of([&] { workspan::parse_mapping(nul, "n.json"); }), Contains("a NUL byte"));
  // A second "lambda" (or "weights") added by hand was taken, the first one ignored.
  for (const std::string member : {"lambda", "weights", "version"}) {
    INFO(member);
    std::string twice = json;
    const std::size_t at = twice.find("\"" + member + "\":");
    REQUIRE(at != std::string::npos);
    twice.insert(at, "\"" + member + "\": 5.0, ");
    CHECK_THAT(error_of([&] { workspan::parse_map(twice, "t.json"); }),
               Contains("t.json: field \"" + member + "\" appears twice in one object"));
  }
  // The same name in two objects is no repetition.
  std::string nested = json;
  nested.insert(nested.find("\"lambda\":"), "\"extra\": {\"lambda\": 1}, ");
  CHECK(error_of([&] { workspan::parse_map(nested, "x.json"); }).empty());
}

TEST_CASE("hostile io: C1 controls and bytes that are not UTF-8 from a file are escaped in errors",
          "[io][hostile]") {
  // The escaping is cli/main.cpp's printable (main 9708179); these are the readers' messages
  // that quote file text and file names, through the command line.
  ScratchDir dir;
  const auto error_line = [&](const std::string& name, const std::string& text) {
    write_text(dir / name, text);
    const workspan::test::RunResult r = workspan::test::run_workspan(
        "convert --in '" + (dir / name).string() + "' -o '" + (dir / "out.csv").string() + "'");
    CHECK(r.exit_code == 1);
    return r.err;
  };
  // U+009B (CSI) in UTF-8, and as a raw byte, in a CSV value and an XYZ value.
  std::string err = error_line("utf8.csv",
                               "x,y,z\n\xc2\x9b"
                               "31m,0,0\n");
  CHECK_THAT(err, Contains("'\\xc2\\x9b31m' in column 'x'"));
  CHECK(err.find("\xc2\x9b") == std::string::npos);
  err = error_line("raw.csv",
                   "x,y,z\n\x9b"
                   "31m,0,0\n");
  CHECK_THAT(err, Contains("'\\x9b31m' in column 'x'"));
  CHECK(err.find('\x9b') == std::string::npos);
  err = error_line("raw.xyz",
                   "0 0 \x9b"
                   "1\n");
  CHECK_THAT(err, Contains("\\x9b1"));
  // In column names: a C1 control, a cut sequence, an overlong form and a surrogate byte by
  // byte; valid UTF-8 past U+009F kept.
  err = error_line("name.csv", "x,y,w\xc2\x85\xe2\x82,\xc0\xaf\xed\xa0\x80\xc3\xa9\n0,0,0,0\n");
  CHECK_THAT(err, Contains("w\\xc2\\x85\\xe2\\x82,\\xc0\\xaf\\xed\\xa0\\x80\xc3\xa9"));
  // In a file name.
  err = error_line(
      "\x9b"
      "1m\xc2\x9b.csv",
      "x,y\n");
  CHECK_THAT(err, Contains("\\x9b1m\\xc2\\x9b.csv"));
  CHECK(err.find('\x9b') == std::string::npos);
}
