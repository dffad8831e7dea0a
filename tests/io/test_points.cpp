// SPDX-License-Identifier: GPL-3.0-or-later
// Point files (io/points.h): every format round-trips exactly and every reader rejects each
// malformed input with a message naming the file and the place.
#include <catch2/catch.hpp>

#include <bit>
#include <cstring>
#include <limits>
#include <random>

#include "common/error.h"
#include "io/points.h"
#include "support/support.h"

using Catch::Matchers::Contains;
using workspan::InputError;
using workspan::PointSet;
using workspan::read_point_file;
using workspan::write_point_file;
using workspan::test::point_error;
using workspan::test::ScratchDir;
using workspan::test::write_text;

namespace {

PointSet random_point_set(int n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  PointSet s;
  s.positions.resize(n, 3);
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) s.positions(i, k) = u(rng) / 3.0;  // not representable in float
  s.extra_names = {"t", "outlier"};
  s.extra.resize(n, 2);
  for (int i = 0; i < n; ++i) {
    s.extra(i, 0) = i * 1e-3 + u(rng) * 1e-9;
    s.extra(i, 1) = i % 7 == 0 ? 1.0 : 0.0;
  }
  return s;
}

std::string binary_ply(const std::string& format, int vertices, int bytes_to_drop = 0,
                       double poison = 0.0) {
  std::string text = "ply\nformat " + format +
                     " 1.0\nelement face 1\nproperty list uchar int vertex_indices\n"
                     "element vertex " +
                     std::to_string(vertices) +
                     "\nproperty float x\nproperty float y\nproperty double z\n"
                     "property uchar red\nend_header\n";
  const bool big = format == "binary_big_endian";
  const auto put = [&](const void* p, std::size_t n) {
    std::string b(static_cast<const char*>(p), n);
    if (big != (std::endian::native == std::endian::big)) std::reverse(b.begin(), b.end());
    text += b;
  };
  const unsigned char three = 3;
  put(&three, 1);
  for (std::int32_t i = 0; i < 3; ++i) put(&i, 4);
  for (int v = 0; v < vertices; ++v) {
    const float x = 0.5f * static_cast<float>(v), y = -0.25f;
    const double z = v == 1 && poison != 0.0 ? poison : 1.0 / 3.0;
    const unsigned char red = static_cast<unsigned char>(200 + v);
    put(&x, 4);
    put(&y, 4);
    put(&z, 8);
    put(&red, 1);
  }
  text.resize(text.size() - static_cast<std::size_t>(bytes_to_drop));
  return text;
}

}  // namespace

TEST_CASE(
    "points: csv, ascii ply, binary ply and pcd round-trip positions and extra columns "
    "exactly",
    "[io][points]") {
  ScratchDir dir;
  const PointSet s = random_point_set(50, 7);
  for (const char* name : {"p.csv", "p.ply", "b.ply", "p.pcd"}) {
    INFO(name);
    write_point_file(dir / name, s, {.binary_ply = std::string(name) == "b.ply"});
    const PointSet r = read_point_file(dir / name);
    CHECK(r.positions == s.positions);
    CHECK(r.extra_names == s.extra_names);
    CHECK(r.extra == s.extra);
  }
  CHECK_THAT(workspan::test::read_text(dir / "b.ply"), Contains("binary_little_endian"));
}

TEST_CASE("points: xyz round-trips positions exactly and drops extra columns", "[io][points]") {
  ScratchDir dir;
  const PointSet s = random_point_set(20, 3);
  write_point_file(dir / "p.xyz", s);
  const PointSet r = read_point_file(dir / "p.xyz");
  CHECK(r.positions == s.positions);
  CHECK(r.extra_names.empty());
  CHECK(workspan::read_points(dir / "p.xyz") == s.positions);
}

TEST_CASE("points: a recording's rate is the median step of its t column", "[io][points]") {
  PointSet s;
  s.positions = Eigen::MatrixX3d::Zero(6, 3);
  CHECK(workspan::recording_rate(s) == 0.0);  // no t column
  s.extra_names = {"outlier", "t"};
  s.extra.resize(6, 2);
  s.extra.col(0).setZero();
  s.extra.col(1) << 0.0, 0.01, 0.02, 0.05, 0.06, 0.07;  // 100 Hz with two samples dropped
  CHECK(workspan::recording_rate(s) == Approx(100.0).epsilon(1e-9));
  s.extra.col(1) << 0.0, 0.0, 0.0, 0.0, 0.01, 0.02;  // t not increasing: unknown
  CHECK(workspan::recording_rate(s) == 0.0);
  s.extra.col(1).setConstant(std::numeric_limits<double>::quiet_NaN());
  CHECK(workspan::recording_rate(s) == 0.0);
}

TEST_CASE("points: the first row where a recording's t decreases", "[io][points]") {
  PointSet s;
  s.positions = Eigen::MatrixX3d::Zero(5, 3);
  CHECK(workspan::first_decreasing_time(s) == -1);  // no t column
  s.extra_names = {"outlier", "t"};
  s.extra.resize(5, 2);
  s.extra.col(0) << 9.0, 8.0, 7.0, 6.0, 5.0;      // not t
  s.extra.col(1) << 0.0, 0.01, 0.01, 0.03, 0.04;  // a repeated time is no decrease
  CHECK(workspan::first_decreasing_time(s) == -1);
  s.extra.col(1) << 0.0, 0.01, 0.03, 0.02, 0.04;
  CHECK(workspan::first_decreasing_time(s) == 3);
  s.extra.col(1) << 0.04, 0.03, 0.02, 0.01, 0.0;
  CHECK(workspan::first_decreasing_time(s) == 1);
}

TEST_CASE("points: csv puts t first and carries columns in any order", "[io][points]") {
  ScratchDir dir;
  write_text(dir / "in.csv", "# a comment\nz,outlier,x,t,y\n3,0,1,0.5,2\n6,1,4,0.6,5\n");
  const PointSet s = read_point_file(dir / "in.csv");
  CHECK(s.positions.row(1) == Eigen::RowVector3d(4, 5, 6));
  CHECK(s.extra_names == std::vector<std::string>{"outlier", "t"});
  write_point_file(dir / "out.csv", s);
  CHECK(workspan::test::read_text(dir / "out.csv") ==
        "t,x,y,z,outlier\n0.5,1,2,3,0\n0.6,4,5,6,1\n");
}

TEST_CASE(
    "points: binary ply in either byte order reads float/double x,y,z, skips earlier "
    "elements and carries other properties",
    "[io][points]") {
  ScratchDir dir;
  for (const char* format : {"binary_little_endian", "binary_big_endian"}) {
    INFO(format);
    write_text(dir / "b.ply", binary_ply(format, 3));
    const PointSet s = read_point_file(dir / "b.ply");
    REQUIRE(s.positions.rows() == 3);
    CHECK(s.positions.row(2) == Eigen::RowVector3d(1.0, -0.25, 1.0 / 3.0));
    CHECK(s.extra_names == std::vector<std::string>{"red"});
    CHECK(s.extra(1, 0) == 201.0);
  }
}

TEST_CASE("points: ascii ply with comments, a face element and an int property", "[io][points]") {
  ScratchDir dir;
  write_text(dir / "a.ply",
             "ply\r\nformat ascii 1.0\r\ncomment hi\r\nelement vertex 2\r\nproperty float x\r\n"
             "property float y\r\nproperty float z\r\nproperty int id\r\nelement face 1\r\n"
             "property list uchar int vertex_indices\r\nend_header\r\n1 2 3 7\r\n4 5 6 8\r\n"
             "3 0 1 1\r\n");
  const PointSet s = read_point_file(dir / "a.ply");
  CHECK(s.positions == (Eigen::MatrixX3d(2, 3) << 1, 2, 3, 4, 5, 6).finished());
  CHECK(s.extra == (Eigen::MatrixXd(2, 1) << 7, 8).finished());
}

TEST_CASE("points: every reader rejects malformed input with the file and place named",
          "[io][points]") {
  ScratchDir dir;
  struct Case {
    const char* name;
    std::string text;
    std::vector<std::string> expected;
  };
  const std::vector<Case> cases = {
      {"num.csv", "x,y,z\n1,2,3\n4,five,6\n", {"num.csv:3:2", "'five'", "not a finite number"}},
      {"nan.csv", "x,y,z\n1,nan,3\n", {"nan.csv:2:2", "not a finite number"}},
      {"inf.csv", "x,y,z\n1,2,inf\n", {"inf.csv:2:3"}},
      {"col.csv", "x,y,t\n1,2,3\n", {"col.csv:1", "no column 'z'"}},
      {"short.csv", "x,y,z\n1,2\n", {"short.csv:2", "2 fields"}},
      {"empty.csv", "", {"empty.csv", "empty"}},
      {"header.csv", "x,y,z\n", {"header.csv", "no data rows"}},
      {"num.xyz", "1 2 3\n4 5 six\n", {"num.xyz:2:3", "'six'"}},
      {"nan.xyz", "# c\n1 2 3\nnan 5 6\n", {"nan.xyz:3:1"}},
      {"inf.xyz", "1 2 -inf\n", {"inf.xyz:1:3"}},
      {"cols.xyz", "1 2 3\n4 5\n", {"cols.xyz:2", "2 fields", "3 (x y z)"}},
      {"empty.xyz", "", {"empty.xyz", "no points"}},
      {"comments.xyz", "# only\n\n", {"comments.xyz", "no points"}},
      {"empty.ply", "", {"empty.ply", "empty"}},
      {"magic.ply", "plx\n", {"magic.ply:1", "not a PLY file"}},
      {"noend.ply", "ply\nformat ascii 1.0\nelement vertex 1\n", {"noend.ply", "end_header"}},
      {"noz.ply",
       "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
       "end_header\n1 2\n",
       {"noz.ply", "no property 'z'"}},
      {"num.ply",
       "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
       "property float z\nend_header\n1 2 3\n4 x5 6\n",
       {"num.ply:9:2", "'x5'", "property 'y'"}},
      {"nan.ply",
       "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
       "property float z\nend_header\n1 2 nan\n",
       {"nan.ply:8:3", "not a finite number"}},
      {"few.ply",
       "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
       "property float z\nend_header\n1 2 3\n",
       {"few.ply", "ends before vertex 2"}},
      {"novertex.ply",
       "ply\nformat ascii 1.0\nelement face 0\nend_header\n",
       {"novertex.ply", "no vertex element"}},
      {"zero.ply",
       "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\n"
       "property float z\nend_header\n",
       {"zero.ply", "no vertices"}},
      {"truncated.ply",
       binary_ply("binary_little_endian", 4, 5),
       {"truncated.ply", "truncated", "bytes"}},
      {"nanbin.ply",
       binary_ply("binary_big_endian", 3, 0, std::numeric_limits<double>::quiet_NaN()),
       {"nanbin.ply", "point 2", "NaN"}},
      {"empty.pcd", "", {"empty.pcd", "empty"}},
      {"garbage.pcd", "this is not a pcd file\n", {"garbage.pcd:1", "unknown PCD header line"}},
      {"num.pcd",
       "VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\n"
       "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\n1 2 3\n4 abc 6\n",
       {"num.pcd:12:2", "'abc'"}},
      {"nan.pcd",
       "VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\nHEIGHT 1\n"
       "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1\nDATA ascii\nnan 2 3\n",
       {"nan.pcd:11:1"}},
      {"noz.pcd",
       "VERSION .7\nFIELDS x y\nSIZE 4 4\nTYPE F F\nCOUNT 1 1\nWIDTH 1\nHEIGHT 1\n"
       "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1\nDATA ascii\n1 2\n",
       {"noz.pcd", "no field 'z'"}},
      {"truncated.pcd",
       "VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 100\nHEIGHT 1\n"
       "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 100\nDATA binary\n0123456789",
       {"truncated.pcd", "truncated"}},
      {"points.txt", "1 2 3\n", {"points.txt", "unknown point file extension"}},
  };
  for (const Case& c : cases) {
    INFO(c.name);
    write_text(dir / c.name, c.text);
    const std::string message = point_error(dir / c.name);
    REQUIRE_FALSE(message.empty());
    for (const std::string& part : c.expected) CHECK_THAT(message, Contains(part));
    CHECK(message.find('\n') == std::string::npos);  // one line
  }
  CHECK_THAT(point_error(dir / "missing.csv"), Contains("missing.csv") && Contains("cannot open"));
}

TEST_CASE("points: writing an empty set or an unknown extension is refused", "[io][points]") {
  ScratchDir dir;
  PointSet empty;
  CHECK_THROWS_AS(write_point_file(dir / "e.csv", empty), InputError);
  const PointSet s = random_point_set(3, 1);
  CHECK_THROWS_WITH(write_point_file(dir / "p.obj", s), Contains("unknown point file extension"));
}
