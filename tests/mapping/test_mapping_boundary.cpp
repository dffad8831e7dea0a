// SPDX-License-Identifier: GPL-3.0-or-later
// The optional "slave_boundary" of a mapping file (mapping/mapping_file.h): exact round trip,
// absent means nullopt, bad shapes name the field, read_mapping ignores it.
#include <catch2/catch.hpp>

#include <cstring>

#include "common/error.h"
#include "mapping/mapping_file.h"
#include "mesh/primitives.h"
#include "support/support.h"

using namespace workspan;
using Catch::Matchers::Contains;
using workspan::test::read_text;
using workspan::test::ScratchDir;

namespace {

TriangleMesh tetrahedron() {
  TriangleMesh m;
  m.V.resize(4, 3);
  m.V << 0.1, 0.2, 0.30000000000000004, 1.0 / 3.0, 0, 0, 0, 1e-300, 0, 0, 0, -0.7;
  m.F.resize(4, 3);
  m.F << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3;
  return m;
}

ThinPlateSpline identity_spline() {
  Eigen::MatrixX3d S(5, 3);
  S << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 1, 1;
  return fit_tps(S, S);
}

}  // namespace

TEST_CASE("mapping file: the slave boundary round-trips exactly and is optional",
          "[mapping][mapping_file]") {
  ScratchDir dir;
  const TriangleMesh t = tetrahedron();
  write_mapping(dir / "with.json", identity_spline(),
                "{\"slave_boundary\": " + slave_boundary_json(t) + "}");
  const std::optional<TriangleMesh> b = read_mapping_boundary(dir / "with.json");
  REQUIRE(b);
  REQUIRE(b->V.rows() == 4);
  CHECK(std::memcmp(b->V.data(), t.V.data(), sizeof(double) * 12) == 0);
  CHECK(b->F == t.F);
  CHECK(read_mapping(dir / "with.json").parts().affine == identity_spline().parts().affine);

  write_mapping(dir / "without.json", identity_spline());
  CHECK_FALSE(read_mapping_boundary(dir / "without.json"));
  CHECK_FALSE(read_mapping_file(dir / "without.json").slave_boundary);
}

TEST_CASE("mapping file: the slave boundary written from the mesh is slave_boundary_json's text",
          "[mapping][mapping_file]") {
  // Vertices with long and awkward doubles, indices past one digit, and the pipeline's extra
  // member beside it: the same bytes either way, and a slave boundary given twice is refused.
  TriangleMesh m = icosphere_mesh(0.1, 2, Eigen::Vector3d(0.3, -1.0 / 3.0, 1e-7));
  m.V(0, 0) = 5e-324;
  m.V(1, 1) = -0.0;
  m.V(2, 2) = 1e300;
  const std::string pipeline = "{\"pipeline\": {\"preset\": \"x\"}}";
  const std::string as_text = mapping_json(
      identity_spline(),
      "{\"pipeline\": {\"preset\": \"x\"}, \"slave_boundary\": " + slave_boundary_json(m) + "}");
  CHECK(mapping_json(identity_spline(), pipeline, &m) == as_text);
  ScratchDir dir;
  write_mapping(dir / "direct.json", identity_spline(), pipeline, &m);
  CHECK(read_text(dir / "direct.json") == as_text);
  CHECK_THROWS_WITH(
      mapping_json(identity_spline(), "{\"slave_boundary\": " + slave_boundary_json(m) + "}", &m),
      Catch::Matchers::Contains("\"slave_boundary\" is reserved"));
}

TEST_CASE("mapping file: a bad slave boundary is an error naming the file and the field",
          "[mapping][mapping_file]") {
  const std::string base = mapping_json(identity_spline());
  const auto with = [&](const std::string& member) {
    return base.substr(0, base.rfind('}')) + ", \"slave_boundary\": " + member + "}";
  };
  const struct {
    std::string member;
    const char* says;
  } cases[] = {
      {"[1, 2]", "must be an object"},
      {"{\"faces\": [[0, 1, 2]]}", "slave_boundary.vertices"},
      {"{\"vertices\": [[0, 0, 0], [1, 0, 0], [0, 1, 0]], \"faces\": [[0, 1, 3]]}",
       "names no vertex"},
      {"{\"vertices\": [[0, 0, 0], [1, 0, 0], [0, 1, 0]], \"faces\": [[0, 1.5, 2]]}",
       "whole number"},
      {"{\"vertices\": [[0, 0, 0], [1, 0, \"x\"], [0, 1, 0]], \"faces\": [[0, 1, 2]]}",
       "slave_boundary.vertices[1]"},
      {"{\"vertices\": [[0, 0, 0]], \"faces\": []}", "slave_boundary.faces"},
  };
  for (const auto& c : cases) {
    INFO(c.member);
    CHECK_THROWS_WITH(parse_mapping_boundary(with(c.member), "m.json"),
                      Contains("m.json") && Contains(c.says));
    CHECK_NOTHROW(parse_mapping(with(c.member), "m.json"));  // the spline alone still reads
  }
  CHECK_FALSE(parse_mapping_boundary(with("null"), "m.json"));
}
