// SPDX-License-Identifier: GPL-3.0-or-later
// build_map (pipeline/pipeline.h) on small simulated demonstrations of scenario 1 (container
// -> mug): the spline reproduces every slave landmark, the mapped master samples land in the
// object, the mapping file reads back bit-identically, the presets are what they say and
// explicit overrides win, and errors name the stage and the demonstration.
#include <catch2/catch.hpp>

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "common/error.h"
#include "demo/simulate.h"
#include "landmarks/ray_sets.h"
#include "mapping/mapping_file.h"
#include "mesh/exact/measures.h"
#include "pipeline/export.h"
#include "pipeline/pipeline.h"
#include "support/support.h"

using namespace workspan;
using Catch::Matchers::Contains;
using workspan::test::same_bits;

namespace {

// 6 s at 500 Hz: 3000 samples, enough for every boundary method, fast enough for a test.
Eigen::MatrixX3d short_demo(const std::string& scenario, std::uint64_t seed) {
  demo::SimulationOptions o;
  o.scenario = scenario;
  o.seed = seed;
  o.duration = 6.0;
  o.rate = 500.0;
  return demo::simulate(o).positions;
}

const Eigen::MatrixX3d& master_demo() {
  static const Eigen::MatrixX3d d = short_demo("container", 1);
  return d;
}

const Eigen::MatrixX3d& slave_demo() {
  static const Eigen::MatrixX3d d = short_demo("mug", 2);
  return d;
}

// The paper preset's spline folds, so it is built with allow_folds (as `reproduce` does).
MapOptions paper_allowing_folds() {
  MapOptions o = map_options(MapPreset::Paper);
  o.allow_folds = true;
  return o;
}

const MapResult& mapped(MapPreset preset) {
  static const MapResult paper = build_map(master_demo(), slave_demo(), paper_allowing_folds());
  static const MapResult recommended =
      build_map(master_demo(), slave_demo(), map_options(MapPreset::Recommended));
  return preset == MapPreset::Paper ? paper : recommended;
}

}  // namespace

TEST_CASE("pipeline: the spline reproduces every slave landmark", "[pipeline]") {
  for (MapPreset p : {MapPreset::Paper, MapPreset::Recommended}) {
    INFO(preset_name(p));
    const MapResult& m = mapped(p);
    REQUIRE(m.report.pairs >= 50);
    CHECK(m.report.max_residual < 1e-12);  // metres; lambda = 0 interpolates
    const Eigen::MatrixX3d image = m.mapping.evaluate(m.landmarks.master);
    CHECK((image - m.landmarks.slave).cwiseAbs().maxCoeff() < 1e-12);
    CHECK(m.report.master.measures.fraction_inside > 0.0);
    CHECK(m.report.slave.measures.volume > 0.0);
  }
}

TEST_CASE("pipeline: mapped master samples land inside the slave object", "[pipeline]") {
  // The object is the mug scenario's truth; the slave boundary is only what 6 s of slave
  // demonstration reached, so fewer mapped samples land inside it. Measured on these
  // demonstrations: recommended 100 % in the object, 32.2 % in the slave boundary; paper
  // 100 % and 23.9 %.
  const TriangleMesh mug = demo::scenario_truth("mug");
  for (MapPreset p : {MapPreset::Paper, MapPreset::Recommended}) {
    INFO(preset_name(p));
    const MapResult& m = mapped(p);
    const double in_object = fraction_inside(mug, m.mapping.evaluate(m.master_samples));
    INFO("in object " << in_object << ", in slave boundary " << m.report.samples_inside);
    CHECK(in_object >= 0.95);
    CHECK(m.report.samples_inside >= 0.15);
    CHECK(m.report.samples_inside ==
          Approx(fraction_inside(m.slave_boundary.mesh, m.mapping.evaluate(m.master_samples))));
  }
}

TEST_CASE("pipeline: MAP.json reads back bit-identically and carries the slave boundary",
          "[pipeline][mapping_file]") {
  test::ScratchDir dir;
  for (MapPreset p : {MapPreset::Paper, MapPreset::Recommended}) {
    INFO(preset_name(p));
    const MapResult& m = mapped(p);
    write_map(dir / "map.json", m);
    const Mapping g = read_map(dir / "map.json");
    CHECK(g.model() == m.mapping.model());
    CHECK(same_bits(g.evaluate(m.master_samples), m.mapping.evaluate(m.master_samples)));
    CHECK(same_bits(g.evaluate_jacobians(m.master_samples),
                    m.mapping.evaluate_jacobians(m.master_samples)));
    const std::optional<TriangleMesh> b = read_mapping_boundary(dir / "map.json");
    REQUIRE(b);
    CHECK(same_bits(b->V, m.slave_boundary.mesh.V));
    CHECK(b->F == m.slave_boundary.mesh.F);
    const MappingFile whole = read_mapping_file(dir / "map.json");
    CHECK(
        same_bits(whole.mapping.evaluate(m.master_samples), m.mapping.evaluate(m.master_samples)));
    REQUIRE(whole.slave_boundary);

    const auto j = nlohmann::json::parse(test::read_text(dir / "map.json"));
    const auto& pipe = j.at("pipeline");
    CHECK(pipe.at("preset") == preset_name(p));
    CHECK(pipe.at("filter") == filter_spec(m.options.filter));
    CHECK(pipe.at("boundary").at("method") == method_name(m.options.boundary.method));
    CHECK(pipe.at("landmarks").at("method") == landmark_method_name(m.options.landmarks.method));
    CHECK(pipe.at("kernel") == kernel_name(m.options.fit.kernel));
    CHECK(pipe.at("counts").at("pairs") == m.report.pairs);
    CHECK(pipe.at("counts").at("master").at("kept") == m.report.master.kept);
  }
}

TEST_CASE("pipeline: the presets are the documented choices and overrides win", "[pipeline]") {
  const MapOptions paper = map_options(MapPreset::Paper);
  CHECK(filter_spec(paper.filter) == "downsample=2000");
  CHECK(paper.boundary.method == BoundaryMethod::Slices);
  CHECK(paper.landmarks.method == LandmarkMethod::PaperRays);
  CHECK(paper.landmarks.paper.d == 10);
  CHECK(paper.fit.kernel == Kernel::Paper);
  CHECK(paper.fit.lambda == 0.0);

  const MapOptions rec = map_options(MapPreset::Recommended);
  CHECK(filter_spec(rec.filter) == "ror=0.005,2");
  CHECK(rec.boundary.method == BoundaryMethod::Convex);
  CHECK(rec.landmarks.method == LandmarkMethod::Fibonacci);
  CHECK(rec.landmarks.count == 100);
  CHECK(rec.fit.kernel == Kernel::Biharmonic);
  CHECK(rec.fit.lambda == 0.0);
  CHECK(MapOptions{}.preset == MapPreset::Recommended);

  MapOverrides o;
  o.filter = parse_filter_spec("none");
  o.boundary = BoundaryMethod::AlphaWrap;
  o.landmarks = LandmarkMethod::AngleMatched;
  o.kernel = Kernel::Wendland;
  o.support = 0.05;
  o.lambda = 1e-6;
  const MapOptions both = map_options(MapPreset::Paper, o);
  CHECK(both.preset == MapPreset::Paper);
  CHECK(filter_spec(both.filter) == "none");
  CHECK(both.boundary.method == BoundaryMethod::AlphaWrap);
  CHECK(both.landmarks.method == LandmarkMethod::AngleMatched);
  CHECK(both.fit.kernel == Kernel::Wendland);
  CHECK(both.fit.support == 0.05);
  CHECK(both.fit.lambda == 1e-6);

  // The two presets give different maps of the same demonstrations.
  CHECK(mapped(MapPreset::Paper).report.master.kept == 2000);
  CHECK(mapped(MapPreset::Recommended).report.master.kept > 2000);
  REQUIRE(mapped(MapPreset::Paper).mapping.tps());
  CHECK(mapped(MapPreset::Paper).mapping.tps()->kernel() == Kernel::Paper);
  CHECK(mapped(MapPreset::Recommended).mapping.model() == MapModel::Radial);
}

TEST_CASE("pipeline: bad options and failing stages name the stage and the demonstration",
          "[pipeline]") {
  MapOverrides bad_filter;
  bad_filter.filter = FilterPipeline{};
  bad_filter.filter->radius = RadiusOptions{-1.0, 2};
  CHECK_THROWS_WITH(map_options(MapPreset::Recommended, bad_filter), Contains("ror"));
  MapOverrides negative;
  negative.lambda = -1.0;
  CHECK_THROWS_AS(map_options(MapPreset::Recommended, negative), InputError);
  MapOverrides wendland;
  wendland.kernel = Kernel::Wendland;
  CHECK_THROWS_WITH(map_options(MapPreset::Paper, wendland), Contains("spline.support"));
  // The recommended preset's radial model has no kernel: a kernel flag is refused, not ignored.
  CHECK_THROWS_WITH(map_options(MapPreset::Recommended, wendland),
                    Contains("radial model has no kernel"));
  // The radial roundings: set on the radial model only, within their ranges.
  MapOverrides sharp;
  sharp.master_sharpness = 300.0;
  sharp.slave_sharpness = 800.0;
  sharp.margin = 0.0;
  const MapOptions sharper = map_options(MapPreset::Recommended, sharp);
  CHECK(sharper.radial_master_sharpness == 300.0);
  CHECK(sharper.radial_sharpness == 800.0);
  CHECK(sharper.radial_margin == 0.0);
  CHECK_THROWS_WITH(map_options(MapPreset::Paper, sharp), Contains("map.model radial"));
  for (const double bad : {0.0, 0.5, 2e4, std::numeric_limits<double>::quiet_NaN()}) {
    INFO(bad);
    MapOverrides o;
    o.master_sharpness = bad;
    CHECK_THROWS_WITH(map_options(MapPreset::Recommended, o), Contains("map.master_sharpness"));
    o = MapOverrides{};
    o.slave_sharpness = bad;
    CHECK_THROWS_WITH(map_options(MapPreset::Recommended, o), Contains("map.slave_sharpness"));
  }
  for (const double bad : {-0.001, 0.06, std::numeric_limits<double>::infinity()}) {
    MapOverrides o;
    o.margin = bad;
    CHECK_THROWS_WITH(map_options(MapPreset::Recommended, o), Contains("map.margin"));
  }
  // The smoothness goal: the preset's 0.1; an explicit sharpness keeps its rounding (goal 0)
  // unless a goal is given too; negative or not finite is refused; radial model only.
  CHECK(map_options(MapPreset::Recommended).radial_smoothness_goal == 100.0);
  CHECK(sharper.radial_smoothness_goal == 0.0);
  MapOverrides both = sharp;
  both.smoothness_goal = 200.0;
  CHECK(map_options(MapPreset::Recommended, both).radial_smoothness_goal == 200.0);
  for (const double bad : {-0.1, std::numeric_limits<double>::infinity()}) {
    MapOverrides o;
    o.smoothness_goal = bad;
    CHECK_THROWS_WITH(map_options(MapPreset::Recommended, o), Contains("map.smoothness_goal"));
  }
  MapOptions no_rate = map_options(MapPreset::Recommended);
  for (const double bad : {0.0, -1.0, std::numeric_limits<double>::infinity()}) {
    no_rate.quality.sample_rate = bad;
    CHECK_THROWS_WITH(check_map_options(no_rate), Contains("map.rate"));
  }
  MapOverrides goal_only;
  goal_only.smoothness_goal = 100.0;
  CHECK_THROWS_WITH(map_options(MapPreset::Paper, goal_only), Contains("map.model radial"));

  const MapNames names{"master 'm.csv'", "slave 's.csv'"};
  MapOverrides few;
  few.filter = FilterPipeline{};
  few.filter->downsample = 10;
  CHECK_THROWS_WITH(
      build_map(master_demo(), slave_demo(), map_options(MapPreset::Paper, few), names),
      Contains("master 'm.csv'") && Contains("only 10 of 3000"));

  Eigen::MatrixX3d flat = slave_demo();
  flat.col(2).setZero();  // a planar "workspace": no boundary encloses it
  try {
    build_map(master_demo(), flat, map_options(MapPreset::Recommended), names);
    FAIL("a planar slave demonstration gave a map");
  } catch (const InputError& e) {
    CHECK_THAT(e.what(), Contains("slave 's.csv'") && Contains("boundary (convex)"));
  }

  Eigen::MatrixX3d nan = master_demo();
  nan(7, 1) = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_WITH(build_map(nan, slave_demo(), map_options(MapPreset::Paper), names),
                    Contains("master 'm.csv'") && Contains("NaN"));
}

TEST_CASE("pipeline: an export folder that the command created is removed when it fails",
          "[pipeline]") {
  test::ScratchDir dir;
  {
    ExportFolder folder(dir / "a/b");
    CHECK(std::filesystem::is_directory(dir / "a/b"));
  }
  CHECK_FALSE(std::filesystem::exists(dir / "a"));
  {
    ExportFolder folder(dir / "kept/");
    folder.keep();
  }
  CHECK(std::filesystem::is_directory(dir / "kept"));
  test::write_text(dir / "file", "x");
  CHECK_THROWS_WITH(ExportFolder(dir / "file"), Contains("is a file"));
}

TEST_CASE("pipeline: a mapping that folds is refused unless folds are allowed", "[pipeline]") {
  REQUIRE(mapped(MapPreset::Paper).report.quality.samples.folded +
              mapped(MapPreset::Paper).report.quality.grid.folded >
          0);
  try {
    (void)build_map(master_demo(), slave_demo(), map_options(MapPreset::Paper));
    FAIL("a folding spline was accepted");
  } catch (const ComputeError& e) {
    CHECK_THAT(e.what(),
               Contains("refused") && Contains("det dg/dx") && Contains("map.allow_folds"));
  }
  // The fold-free models do not fold on the samples or the grid.
  for (MapModel model : {MapModel::Radial, MapModel::Flow}) {
    INFO(map_model_name(model));
    MapOverrides o;
    o.model = model;
    const MapResult m =
        build_map(master_demo(), slave_demo(), map_options(MapPreset::Recommended, o));
    CHECK(m.report.quality.samples.folded == 0);
    CHECK(m.report.quality.grid.folded == 0);
    CHECK(m.report.quality.grid.points > 1000);
    CHECK(m.report.max_residual <= 1e-9);
  }
}

TEST_CASE("pipeline: the fold fraction and the largest distance outside match direct measures",
          "[pipeline]") {
  for (MapPreset p : {MapPreset::Paper, MapPreset::Recommended}) {
    INFO(preset_name(p));
    const MapResult& m = mapped(p);
    const Eigen::MatrixX3d& X = m.master_samples;
    // det(dg/dx) from central differences of g itself, not from its analytic Jacobian.
    const double h = 1e-6;
    Eigen::Index folded = 0;
    for (Eigen::Index i = 0; i < X.rows(); ++i) {
      Eigen::Matrix3d J;
      for (int c = 0; c < 3; ++c) {
        Eigen::MatrixX3d pm(2, 3);
        pm.row(0) = X.row(i);
        pm.row(1) = X.row(i);
        pm(0, c) += h;
        pm(1, c) -= h;
        const Eigen::MatrixX3d g = m.mapping.evaluate(pm);
        J.col(c) = (g.row(0) - g.row(1)).transpose() / (2 * h);
      }
      if (J.determinant() <= 0.0) ++folded;
    }
    const double fraction = static_cast<double>(folded) / static_cast<double>(X.rows());
    INFO("folded: report " << m.report.folded << ", differences " << fraction);
    CHECK(std::abs(m.report.folded - fraction) <= 1e-3);
    // The farthest mapped sample outside the slave boundary, by exact point-to-mesh distance.
    const Eigen::MatrixX3d image = m.mapping.evaluate(X);
    const Eigen::MatrixX3d closest = closest_points(m.slave_boundary.mesh, image);
    const std::vector<bool> in = inside(m.slave_boundary.mesh, image);
    double farthest = 0.0;
    for (Eigen::Index i = 0; i < image.rows(); ++i)
      if (!in[static_cast<std::size_t>(i)])
        farthest = std::max(farthest, (image.row(i) - closest.row(i)).norm());
    CHECK(m.report.max_outside == Approx(farthest).margin(1e-9));
  }
}

TEST_CASE("map: the master boundary's refinement ends where the map is strongly anisotropic",
          "[pipeline]") {
  // Wrist -> pot from 8 s demonstrations: the radial map stretches some master edges about 20
  // times, and splitting them left new edges as long in the image, a few per round; without
  // the round limit the check ran for minutes, up to the face limit (200,000).
  demo::SimulationOptions o;
  o.duration = 8.0;
  o.rate = 500.0;
  o.scenario = "wrist";
  o.seed = 4;
  const Eigen::MatrixX3d master = demo::simulate(o).positions;
  o.scenario = "pot";
  o.seed = 5;
  const Eigen::MatrixX3d slave = demo::simulate(o).positions;
  const MapResult m = build_map(master, slave, map_options(MapPreset::Recommended));
  CHECK(m.mapped_master_boundary.F.rows() < 180000);
  CHECK(m.report.quality.samples.folded == 0);
}

TEST_CASE("pipeline: the radial roundings are softened while the map is rougher than the goal",
          "[pipeline]") {
  const MapResult& preset = mapped(MapPreset::Recommended);
  const MapOptions o = map_options(MapPreset::Recommended);
  const auto sharpness = [](const MapResult& m) {
    const RadialHulls& h = m.mapping.radial()->parts().hulls;
    return std::pair{h.master_sharpness, h.sharpness};
  };
  // The smoothness the search measured is the check's, on the map it kept.
  const MapReport& r = preset.report;
  REQUIRE(!r.rounding_smoothness_per_s.empty());
  CHECK(r.rounding_smoothness_per_s.back() == r.quality.smoothness_p999_per_s);
  CHECK(sharpness(preset) == std::pair{r.rounding_factor * o.radial_master_sharpness,
                                       r.rounding_factor * o.radial_sharpness});
  // A goal no map meets: every factor is tried, the last one kept.
  MapOverrides strict;
  strict.smoothness_goal = 1e-9;
  const MapResult soft =
      build_map(master_demo(), slave_demo(), map_options(MapPreset::Recommended, strict));
  const std::size_t tried = std::size(kRadialSoftening) + 1;
  REQUIRE(soft.report.rounding_smoothness_per_s.size() == tried);
  const double last = kRadialSoftening[tried - 2];
  CHECK(soft.report.rounding_factor == last);
  CHECK(sharpness(soft) == std::pair{last * o.radial_master_sharpness, last * o.radial_sharpness});
  CHECK(soft.report.rounding_smoothness_per_s.back() == soft.report.quality.smoothness_p999_per_s);
  CHECK(soft.report.quality.samples.folded == 0);
  CHECK(soft.report.max_residual < 1e-12);
  // A goal every map meets, or none: the rounding as given.
  MapOverrides loose;
  loose.smoothness_goal = 1e9;
  const MapResult kept =
      build_map(master_demo(), slave_demo(), map_options(MapPreset::Recommended, loose));
  CHECK(kept.report.rounding_smoothness_per_s.size() == 1);
  CHECK(kept.report.rounding_factor == 1.0);
  CHECK(sharpness(kept) == std::pair{o.radial_master_sharpness, o.radial_sharpness});
  MapOverrides off;
  off.master_sharpness = o.radial_master_sharpness;
  const MapResult fixed =
      build_map(master_demo(), slave_demo(), map_options(MapPreset::Recommended, off));
  CHECK(fixed.report.rounding_smoothness_per_s.empty());
  CHECK(fixed.report.rounding_factor == 1.0);
  CHECK(same_bits(fixed.mapping.radial()->parts().weights, kept.mapping.radial()->parts().weights));
}

TEST_CASE("pipeline: the shell's master planes are a coarser polytope holding the master hull",
          "[pipeline]") {
  const MapResult& m = mapped(MapPreset::Recommended);
  const RadialMap* r = m.mapping.radial();
  REQUIRE(r != nullptr);
  const RadialParts& p = r->parts();
  REQUIRE(p.hulls.profile == RadialProfile::Shell);
  const Eigen::MatrixX3d fine =
      hull_planes(m.master_boundary.mesh, p.master.origin, p.master.scale);
  const Eigen::MatrixX3d& coarse = p.hulls.master_planes;
  CHECK(coarse.rows() <= fine.rows());  // (a short recording has few hull vertices to thin)
  // Every vertex of the master boundary on the inner side of every coarse plane (a . q <= 1),
  // and some vertex on each plane: pushed out exactly to support the hull.
  const Eigen::MatrixX3d Q =
      (m.master_boundary.mesh.V.rowwise() - p.master.origin.transpose()).array().rowwise() /
      p.master.scale.transpose().array();
  const Eigen::MatrixXd side = Q * coarse.transpose();
  CHECK(side.maxCoeff() <= 1.0 + 1e-12);
  CHECK((side.colwise().maxCoeff().array() - 1.0).abs().maxCoeff() <= 1e-12);
  // The coarse polytope exceeds the hull by about the thinning cell (3 % of the extent) along the
  // rays: at most 5 % of the radius (3.8 % here).
  const Eigen::MatrixX3d U = fibonacci_directions(2000);
  for (Eigen::Index i = 0; i < U.rows(); ++i) {
    const Eigen::Vector3d u = U.row(i).transpose();
    const double rho_fine = 1.0 / (fine * u).maxCoeff(), rho_coarse = 1.0 / (coarse * u).maxCoeff();
    CHECK(rho_coarse >= rho_fine * (1.0 - 1e-12));
    CHECK(rho_coarse <= rho_fine * 1.05);
  }
}
