// SPDX-License-Identifier: GPL-3.0-or-later
// The mapping file's reader refuses stored numbers that are not what the fit makes of the file's
// own landmarks, where the landmark check cannot see them (every landmark still hit): the radial
// hull variant's correction support, a polynomial or core radius it does not use, the radial
// spline's side conditions; a spline's condition estimate (which set the landmark tolerance), its
// normalisation and centres, and a support radius its kernel has not (mapping/mapping_file.cpp,
// require_radial_fit and require_spline_fit).
#include <catch2/catch.hpp>

#include <Eigen/Dense>
#include <cmath>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "common/error.h"
#include "landmarks/ray_sets.h"
#include "mapping/hull_radius.h"
#include "mapping/mapping.h"
#include "mapping/mapping_file.h"
#include "mapping/radial.h"
#include "support/support.h"

using namespace workspan;
using Catch::Matchers::Contains;
using nlohmann::json;

namespace {

// A radial map between a box (master) and an octahedron (slave), landmarks on both along 100
// fibonacci directions of the frames; `hulls`: the hull variant (shell profile), else the
// spline variant.
Mapping box_to_octahedron(bool hulls) {
  const RadialFrame master{Eigen::Vector3d(0.1, 0.2, -0.3), Eigen::Vector3d(0.3, 0.2, 0.25)};
  const RadialFrame slave{Eigen::Vector3d(1.0, -2.0, 0.5), Eigen::Vector3d(0.2, 0.4, 0.3)};
  Eigen::MatrixX3d Am(6, 3), As(8, 3);
  Am << 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1;
  for (int k = 0; k < 8; ++k)
    As.row(k) = Eigen::RowVector3d(k & 1 ? 1 : -1, k & 2 ? 1 : -1, k & 4 ? 1 : -1) / 1.2;
  const Eigen::MatrixX3d U = fibonacci_directions(100);
  Eigen::MatrixX3d source(100, 3), target(100, 3);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d u = U.row(i).transpose();
    source.row(i) =
        (master.origin + master.scale.cwiseProduct(u / (Am * u).maxCoeff())).transpose();
    target.row(i) = (slave.origin + slave.scale.cwiseProduct(u / (As * u).maxCoeff())).transpose();
  }
  RadialHulls h;
  if (hulls) {
    h.master_planes = Am;
    h.slave_planes = As;
  }
  return fit_radial(source, target, master, slave, RadialOptions{}, h);
}

ThinPlateSpline example_spline() {
  const Eigen::MatrixX3d S = workspan::test::random_points(60, 7, 0.2);
  Eigen::MatrixX3d T = S * 1.3;
  T.col(2) += S.col(0).array().square().matrix();
  return fit_tps(S, T, FitOptions{Kernel::Paper, 0.0, 0.0});
}

std::string edited(const Mapping& g, const std::function<void(json&)>& edit) {
  json j = json::parse(mapping_json(g));
  edit(j);
  return j.dump();
}

}  // namespace

TEST_CASE("mapping file: a radial hull map's correction support is its profile's, on both sides",
          "[mapping][mapping_file]") {
  const Mapping g = box_to_octahedron(true);
  REQUIRE(g.radial()->parts().hulls.correction_support == RadialHulls::kShellSupport);
  CHECK_NOTHROW(parse_map(mapping_json(g), "m.json"));
  // Bumps of 0.15 about 100 directions reach no other landmark direction: every support hits
  // every landmark, and moved the points between them (0.3 mm on a written map).
  for (const double support : {1e-300, 0.075, 0.15 * (1 + 1e-12), 0.3}) {
    CAPTURE(support);
    const std::string text =
        edited(g, [&](json& j) { j["hulls"]["correction_support"] = support; });
    CHECK_THROWS_WITH(parse_map(text, "m.json"), Contains("m.json") &&
                                                     Contains("hulls.correction_support") &&
                                                     Contains("0.15"));
  }
  // The fit takes the profile's support only, so that it writes no file the reader refuses.
  RadialHulls h = g.radial()->parts().hulls;
  h.correction_support = 0.1;
  const RadialParts& p = g.radial()->parts();
  CHECK_THROWS_WITH(fit_radial(p.source, p.target, p.master, p.slave, RadialOptions{}, h),
                    Contains("correction support") && Contains("0.15"));
}

TEST_CASE(
    "mapping file: a radial hull map with a polynomial or a core beyond its landmarks is "
    "refused, though it evaluates the same",
    "[mapping][mapping_file]") {
  const Mapping g = box_to_octahedron(true);
  CHECK_THROWS_WITH(parse_map(edited(g, [](json& j) { j["polynomial"][0] = 1.0; }), "m.json"),
                    Contains("\"polynomial\""));
  CHECK_THROWS_WITH(parse_map(edited(g, [](json& j) { j["core"]["radius"] = 1e299; }), "m.json"),
                    Contains("core.radius"));
}

TEST_CASE("mapping file: a radial spline whose polynomial was moved into its weights is refused",
          "[mapping][mapping_file]") {
  const Mapping g = box_to_octahedron(false);
  const RadialParts& p = g.radial()->parts();
  REQUIRE(p.hulls.empty());
  CHECK_NOTHROW(parse_map(mapping_json(g), "m.json"));
  // f(u_j) = sum_k c_k |u_j - u_k|^3 + p0 + p.u_j stays at every landmark direction when p
  // gains dp and c loses K^-1 P dp: the landmarks are hit, the map between them is not the fit's
  // (its side conditions P^T c = 0 no longer hold).
  const Eigen::MatrixX3d& U = p.directions;
  const Eigen::Index m = U.rows();
  Eigen::MatrixXd K(m, m), P(m, 4);
  for (Eigen::Index j = 0; j < m; ++j) {
    for (Eigen::Index k = 0; k < m; ++k) K(j, k) = std::pow((U.row(j) - U.row(k)).norm(), 3);
    P.row(j) << 1.0, U(j, 0), U(j, 1), U(j, 2);
  }
  const Eigen::Vector4d dp(0.05, 0.02, -0.01, 0.03);
  const Eigen::VectorXd c = p.weights - K.partialPivLu().solve(P * dp);
  const std::string text = edited(g, [&](json& j) {
    for (Eigen::Index k = 0; k < m; ++k) j["weights"][std::size_t(k)] = c(k);
    for (int i = 0; i < 4; ++i) j["polynomial"][std::size_t(i)] = p.polynomial(i) + dp(i);
  });
  CHECK_THROWS_WITH(parse_map(text, "m.json"), Contains("side conditions"));
}

TEST_CASE(
    "mapping file: a spline's stored condition estimate no longer loosens its landmark "
    "check",
    "[tps][mapping_file]") {
  const ThinPlateSpline g = example_spline();
  CHECK_NOTHROW(parse_mapping(mapping_json(g), "s.json"));
  // Five weights moved by up to 1e-4 along a null vector of the side conditions (so that those
  // still hold) move the landmarks by about 1e-5 m: refused whatever the file says its condition
  // is (null or 1e13 let it through, 1e-13 x 1e13 x the extent being decimetres).
  const SplineParts& p = g.parts();
  Eigen::Matrix<double, 4, 5> Pt;
  for (int k = 0; k < 5; ++k) {
    Pt(0, k) = 1.0;
    Pt.block<3, 1>(1, k) = (p.centres.row(k + 3).transpose() - p.centre) / p.scale;
  }
  Eigen::VectorXd v = Pt.fullPivLu().kernel().col(0);
  v *= 1e-4 / v.cwiseAbs().maxCoeff();
  for (const json& condition : {json(g.condition_estimate()), json(nullptr), json(1e13)}) {
    CAPTURE(condition.dump());
    const std::string text = edited(Mapping(g), [&](json& j) {
      j["condition"] = condition;
      for (int k = 0; k < 5; ++k)
        j["weights"][std::size_t(k + 3)][0] =
            j["weights"][std::size_t(k + 3)][0].get<double>() + v(k);
    });
    CHECK_THROWS_WITH(parse_mapping(text, "s.json"), Contains("does not send its landmarks"));
  }
}

TEST_CASE("mapping file: a spline's normalisation, centres and support are the fit's",
          "[tps][mapping_file]") {
  const ThinPlateSpline g = example_spline();
  const Mapping m(g);
  // A paper spline has no support radius (the fit writes 0; it was read and ignored).
  CHECK_THROWS_WITH(parse_mapping(edited(m, [](json& j) { j["support"] = 0.5; }), "s.json"),
                    Contains("\"support\"") && Contains("paper"));
  // A centre with no weight added: the same map, but not the one fitted to these landmarks.
  CHECK_THROWS_WITH(parse_mapping(edited(m,
                                         [](json& j) {
                                           j["centres"].push_back({0.5, 0.5, 0.5});
                                           j["weights"].push_back({0.0, 0.0, 0.0});
                                         }),
                                  "s.json"),
                    Contains("\"centres\"") && Contains("distinct sources"));
  // A centre moved (its weight kept): the landmarks are missed.
  CHECK_THROWS_WITH(
      parse_mapping(
          edited(m, [](json& j) { j["centres"][3][0] = j["centres"][3][0].get<double>() + 1e-6; }),
          "s.json"),
      Contains("does not send its landmarks"));
  CHECK_THROWS_WITH(parse_mapping(edited(m,
                                         [](json& j) {
                                           j["normalisation"]["scale"] =
                                               j["normalisation"]["scale"].get<double>() *
                                               (1 + 1e-9);
                                         }),
                                  "s.json"),
                    Contains("normalisation"));
}

TEST_CASE("mapping file: the mapping seeds of the fuzz corpus are maps the reader takes",
          "[mapping][mapping_file]") {
  // A seed the reader refuses fuzzes only the refusal: the radial seed had gone stale (its
  // landmark 6 missed by 0.3 mm under the current radial map) and reached no evaluation.
  for (const char* target : {"mapping_file", "mapping_eval"}) {
    for (const char* seed : {"flow.json", "radial.json", "tps_paper.json", "tps_wendland.json"}) {
      const std::filesystem::path path =
          std::filesystem::path(WORKSPAN_SOURCE_DIR) / "tests/fuzz/corpus" / target / seed;
      CAPTURE(path.string());
      CHECK_NOTHROW(read_map(path));
    }
  }
}

namespace {

// The octahedron of box_to_octahedron's slave side as a mesh in metres, its faces outward:
// the vertices +-`reach` e_k of the slave frame (1.2 is the one its planes describe).
TriangleMesh slave_octahedron(const Mapping& g, double reach) {
  const RadialFrame& f = g.radial()->parts().slave;
  TriangleMesh m;
  m.V.resize(6, 3);
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d e = Eigen::Vector3d::Zero();
    e(k) = reach;
    m.V.row(2 * k) = (f.origin + f.scale.cwiseProduct(e)).transpose();
    m.V.row(2 * k + 1) = (f.origin - f.scale.cwiseProduct(e)).transpose();
  }
  m.F.resize(8, 3);
  int row = 0;
  for (int x : {0, 1})
    for (int y : {2, 3})
      for (int z : {4, 5}) {
        // Outward when (x, y, z) is of positive orientation: an odd count of minus signs flips.
        const bool flip = ((x & 1) + (y & 1) + (z & 1)) % 2 == 1;
        m.F.row(row++) = flip ? Eigen::RowVector3i(x, z, y) : Eigen::RowVector3i(x, y, z);
      }
  return m;
}

}  // namespace

TEST_CASE(
    "mapping file: a radial hull map's slave planes are those of the slave boundary it carries",
    "[mapping][mapping_file]") {
  const Mapping g = box_to_octahedron(true);
  const TriangleMesh octahedron = slave_octahedron(g, 1.2);
  REQUIRE(hull_planes(octahedron, g.radial()->parts().slave.origin, g.radial()->parts().slave.scale)
              .rows() == 8);
  const std::string written = mapping_json(g, {}, &octahedron);
  CHECK_NOTHROW(parse_map(written, "m.json"));
  const json j = json::parse(written);
  // A plane beyond every other (a / 10: outside the rounding's window in every direction)
  // changes no value, so every landmark is still hit; it is no face's plane.
  json extra = j;
  extra["hulls"]["slave_planes"].push_back({0.1 / 1.2, 0.1 / 1.2, 0.1 / 1.2});
  CHECK_THROWS_WITH(parse_map(extra.dump(), "m.json"),
                    Contains("m.json") && Contains("hulls.slave_planes") && Contains("row 8") &&
                        Contains("plane of no face"));
  // A carried boundary grown by 1 % is not the one the landmarks were cast on: not compared
  // here (the clamp refuses it, and evaluation does not use it).
  const TriangleMesh grown = slave_octahedron(g, 1.2 * 1.01);
  CHECK_NOTHROW(parse_map(mapping_json(g, {}, &grown), "m.json"));
  // Without a carried boundary the planes are not compared (a file of `tps fit`'s kind has
  // none; every radial file `map` writes carries one).
  json bare = extra;
  bare.erase("slave_boundary");
  CHECK_NOTHROW(parse_map(bare.dump(), "m.json"));
}
