// SPDX-License-Identifier: GPL-3.0-or-later
// The simulator (lib/demo): kinematics, the presets' shapes, demonstrations inside their
// regions, outliers, determinism, bad input, and the shipped datasets.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

#include "boundary/boundary.h"
#include "common/csv.h"
#include "demo/arm.h"
#include "demo/objects.h"
#include "demo/simulate.h"
#include "io/mesh_io.h"
#include "mesh/exact/measures.h"
#include "support/support.h"

using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;
using namespace workspan;
using namespace workspan::demo;
using workspan::test::read_text;
using workspan::test::run_workspan;
using workspan::test::ScratchDir;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

SimulationOptions short_run(const std::string& scenario, std::uint64_t seed = 7) {
  SimulationOptions o;
  o.scenario = scenario;
  o.seed = seed;
  o.duration = 20.0;
  o.rate = 250.0;
  return o;
}

}  // namespace

TEST_CASE(
    "demo: every arm posture of a demonstration respects the joint limits and segment lengths",
    "[demo]") {
  for (const std::string& preset : arm_preset_names()) {
    INFO(preset);
    const ArmModel m = arm_preset(preset, 1.70);
    CHECK(m.upper_arm == Approx(0.186 * 1.70));
    CHECK(m.forearm == Approx(0.146 * 1.70));
    CHECK(m.hand == Approx(0.108 * 1.70));
    const Demonstration d = simulate(short_run(preset));
    REQUIRE(d.joints.rows() == d.positions.rows());
    REQUIRE(d.joints.cols() == kArmJoints);
    Eigen::Index violations = 0;
    double worst_length_error = 0.0;
    for (Eigen::Index k = 0; k < d.joints.rows(); ++k) {
      const JointAngles q = d.joints.row(k).transpose();
      if (!within_limits(m, q, 1e-12)) ++violations;
      const ArmPose p = forward_kinematics(m, q);
      worst_length_error =
          std::max({worst_length_error, std::abs((p.elbow - p.shoulder).norm() - m.upper_arm),
                    std::abs((p.wrist - p.elbow).norm() - m.forearm)});
      CHECK((p.grip - p.wrist).norm() <= m.hand);
    }
    CHECK(violations == 0);
    CHECK(worst_length_error < 1e-12);
  }
}

TEST_CASE("demo: the healthy preset's joint limits are the AAOS normal ranges", "[demo]") {
  const ArmModel m = arm_preset("healthy");
  CHECK(m.upper[kShoulderFlexion] == Approx(180 * kDeg));
  CHECK(m.lower[kShoulderFlexion] == Approx(-60 * kDeg));
  CHECK(m.upper[kShoulderAbduction] == Approx(180 * kDeg));
  CHECK(m.upper[kShoulderRotation] == Approx(70 * kDeg));
  CHECK(m.lower[kShoulderRotation] == Approx(-90 * kDeg));
  CHECK(m.upper[kElbowFlexion] == Approx(150 * kDeg));
  CHECK(m.upper[kPronation] == Approx(80 * kDeg));
  CHECK(m.lower[kPronation] == Approx(-80 * kDeg));
  CHECK(m.upper[kWristFlexion] == Approx(80 * kDeg));
  CHECK(m.lower[kWristFlexion] == Approx(-70 * kDeg));
  CHECK(m.upper[kWristDeviation] == Approx(20 * kDeg));
  CHECK(m.lower[kWristDeviation] == Approx(-30 * kDeg));
}

TEST_CASE("demo: forward kinematics bends each joint the documented way", "[demo]") {
  ArmModel m = arm_preset("healthy");
  m.shoulder.setZero();
  JointAngles q = JointAngles::Zero();
  q[kGripReach] = 0.5;
  const ArmPose hanging = forward_kinematics(m, q);
  CHECK(hanging.grip.z() < hanging.wrist.z());  // arm hangs down
  q[kShoulderFlexion] = 90 * kDeg;
  CHECK(forward_kinematics(m, q).elbow.y() == Approx(m.upper_arm));  // flexion lifts forward
  q[kShoulderFlexion] = 0;
  q[kShoulderAbduction] = 90 * kDeg;
  CHECK(forward_kinematics(m, q).elbow.x() == Approx(m.upper_arm));  // abduction: outward (+x)
  q[kShoulderAbduction] = 0;
  q[kElbowFlexion] = 90 * kDeg;
  const ArmPose bent = forward_kinematics(m, q);
  CHECK(bent.wrist.y() == Approx(m.forearm));  // forearm forward
  q[kShoulderRotation] = 30 * kDeg;            // internal rotation: the hand swings medially
  CHECK(forward_kinematics(m, q).wrist.x() < -0.1 * m.forearm);
}

TEST_CASE("demo: the wrist preset's positions lie within one hand length of the wrist centre",
          "[demo]") {
  const ArmModel m = arm_preset("wrist");
  const Eigen::Vector3d wrist = forward_kinematics(m, m.rest).wrist;
  const Demonstration d = simulate(short_run("wrist"));
  const SimulationOptions o;
  const double slack = std::sqrt(3.0) * (o.tremor + o.resolution);
  double farthest = 0.0;
  for (Eigen::Index k = 0; k < d.positions.rows(); ++k) {
    farthest = std::max(farthest, (d.positions.row(k).transpose() - wrist).norm());
  }
  CHECK(farthest <= m.hand + slack);
  CHECK(farthest > 0.5 * m.hand);  // and it does explore
}

TEST_CASE(
    "demo: the hypertonic workspace is C-shaped: its convex hull is at least 1.5 times its "
    "volume",
    "[demo]") {
  TruthReport report;
  const TriangleMesh truth = scenario_truth("hypertonic", {}, &report);
  REQUIRE(check_mesh(truth).ok());
  const Eigen::MatrixX3d P = arm_reach_samples("hypertonic", 20000);
  const double hull = volume(convex_hull(P));
  INFO("hull " << hull << " m^3, truth " << report.volume << " m^3, ratio "
               << hull / report.volume);
  CHECK(hull / report.volume >= 1.5);
  // The wrap encloses its samples: every sampled reach is inside the truth.
  CHECK(fraction_inside(truth, P) > 0.999);
}

TEST_CASE("demo: object demonstrations stay inside their object, less the injected outliers",
          "[demo]") {
  for (const char* scenario : {"container", "mug", "pot", "sphere"}) {
    INFO(scenario);
    SimulationOptions o = short_run(scenario);
    o.outliers = 0.02;
    const Demonstration d = simulate(o);
    const ObjectRegion region = object_region(o);
    const std::vector<bool> in = contains(region, d.positions);
    const TriangleMesh truth = scenario_truth(scenario, o);
    const std::vector<bool> in_truth = inside(truth, d.positions);
    Eigen::Index inlier_outside = 0, outliers = 0, outlier_moved = 0;
    for (std::size_t k = 0; k < in.size(); ++k) {
      if (d.outlier[k]) {
        ++outliers;
      } else if (!in[k] || !in_truth[k]) {
        ++inlier_outside;
      }
    }
    CHECK(inlier_outside == 0);
    CHECK(outliers == static_cast<Eigen::Index>(std::round(0.02 * d.t.size())));
    // The same seed without outliers: the spikes are the only difference, each 1..5 cm.
    o.outliers = 0.0;
    const Demonstration clean = simulate(o);
    for (Eigen::Index k = 0; k < d.t.size(); ++k) {
      const double jump = (d.positions.row(k) - clean.positions.row(k)).norm();
      if (d.outlier[static_cast<std::size_t>(k)]) {
        outlier_moved += jump > 0.0099 && jump < 0.0501;
      } else {
        CHECK(jump == 0.0);
      }
    }
    CHECK(outlier_moved == outliers);
  }
}

TEST_CASE("demo: demonstrations explore their region: they reach near every wall", "[demo]") {
  const Demonstration d = simulate(short_run("container"));
  const Eigen::Vector3d lo = d.positions.colwise().minCoeff(),
                        hi = d.positions.colwise().maxCoeff();
  const Eigen::Vector3d half(0.15, 0.09, 0.06);
  for (int a = 0; a < 3; ++a) {
    CHECK(hi[a] > 0.8 * half[a]);
    CHECK(lo[a] < -0.8 * half[a]);
  }
}

TEST_CASE("demo: tremor is sub-millimetre and the positions sit on the device's 0.03 mm grid",
          "[demo]") {
  SimulationOptions o = short_run("mug");
  const Demonstration with = simulate(o);
  // The same wall margin (it includes the tremor bound), so the same targets.
  o.tip_radius = o.tip_radius + std::sqrt(3.0) * o.tremor + o.resolution;
  o.tremor = 0.0;
  o.resolution = 0.0;
  const Demonstration without = simulate(o);
  const double worst = (with.positions - without.positions).cwiseAbs().maxCoeff();
  CHECK(worst > 0.02e-3);
  CHECK(worst <= 0.1e-3 + 0.015e-3 + 1e-12);
  for (Eigen::Index k = 0; k < 200; ++k) {
    for (int a = 0; a < 3; ++a) {
      const double steps = with.positions(k, a) / 0.03e-3;
      CHECK(std::abs(steps - std::round(steps)) < 1e-6);
    }
  }
}

TEST_CASE("demo: a lower rate samples the same trajectory", "[demo]") {
  SimulationOptions o = short_run("hypertonic");
  o.rate = 1000.0;
  o.duration = 5.0;
  const Demonstration fast = simulate(o);
  o.rate = 100.0;
  const Demonstration slow = simulate(o);
  REQUIRE(slow.t.size() == 500);
  for (Eigen::Index k = 0; k < slow.t.size(); ++k) {
    CHECK(slow.positions.row(k) == fast.positions.row(10 * k));
  }
}

TEST_CASE("demo: object truths are closed, outward meshes with the analytic volume", "[demo]") {
  for (const char* scenario : {"container", "mug", "pot", "sphere"}) {
    INFO(scenario);
    TruthReport r;
    const TriangleMesh mesh = scenario_truth(scenario, {}, &r);
    CHECK(check_mesh(mesh).ok());
    CHECK(r.volume == Approx(volume(mesh)));
    // Inscribed polygons lose a little: within 0.1 % for the 128-gon and the icosphere.
    CHECK(r.volume <= r.analytic_volume * (1 + 1e-12));
    CHECK(r.volume >= 0.999 * r.analytic_volume);
  }
  CHECK(region_volume(container_region()) == Approx(0.30 * 0.18 * 0.12));
  CHECK(region_volume(pot_region()) == Approx(std::numbers::pi * 0.12 * 0.12 * 0.14));
}

TEST_CASE("demo: simulate writes t,x,y,z (+ outlier) and the same seed gives the same bytes",
          "[demo][cli]") {
  ScratchDir dir;
  const std::string base = "simulate --scenario mug --duration 3 --rate 200 --outliers 0.05 ";
  REQUIRE(run_workspan(base + "--seed 11 -o a.csv --truth a.ply", dir.path()).exit_code == 0);
  REQUIRE(run_workspan(base + "--seed 11 -o b.csv --truth b.ply", dir.path()).exit_code == 0);
  REQUIRE(run_workspan(base + "--seed 12 -o c.csv", dir.path()).exit_code == 0);
  CHECK(read_text(dir / "a.csv") == read_text(dir / "b.csv"));
  CHECK(read_text(dir / "a.ply") == read_text(dir / "b.ply"));
  CHECK(read_text(dir / "a.csv") != read_text(dir / "c.csv"));
  const CsvTable t = read_csv(dir / "a.csv", {"t", "x", "y", "z", "outlier"});
  CHECK(t.columns == std::vector<std::string>{"t", "x", "y", "z", "outlier"});
  CHECK(t.values.rows() == 600);
  CHECK(t.values.col(4).sum() == 30.0);  // 5 % of 600, labelled
  CHECK(check_mesh(read_mesh(dir / "a.ply")).ok());
  REQUIRE(run_workspan("simulate --scenario wrist --seed 3 --duration 1 -o w.csv", dir.path())
              .exit_code == 0);
  CHECK(read_csv(dir / "w.csv").columns == std::vector<std::string>{"t", "x", "y", "z"});
}

TEST_CASE("demo: a closed mesh file can be the region; an open one is refused", "[demo][cli]") {
  ScratchDir dir;
  // The pot truth written as a mesh file is a region like any CAD model.
  TriangleMesh pot = scenario_truth("pot");
  write_mesh_ply(dir / "pot.ply", pot);
  const auto ok = run_workspan(
      "simulate --scenario mesh --region pot.ply --seed 5 --duration 10 --rate 100 -o in.csv",
      dir.path());
  REQUIRE(ok.exit_code == 0);
  const Eigen::MatrixX3d P = read_csv_points(dir / "in.csv");
  CHECK(fraction_inside(pot, P) == 1.0);
  CHECK((P.colwise().maxCoeff() - P.colwise().minCoeff()).minCoeff() > 0.08);  // explores

  TriangleMesh open = pot;
  open.F.conservativeResize(open.F.rows() - 1, 3);  // one face missing
  write_mesh_ply(dir / "open.ply", open);
  const auto bad = run_workspan(
      "simulate --scenario mesh --region open.ply --seed 5 --duration 4 -o out.csv", dir.path());
  CHECK(bad.exit_code == 1);
  CHECK_THAT(bad.err, StartsWith("workspan: error: ") && Contains("open.ply"));
  CHECK(std::count(bad.err.begin(), bad.err.end(), '\n') == 1);
  CHECK(!std::filesystem::exists(dir / "out.csv"));
}

TEST_CASE("demo: bad simulate input gives one clear error line and no file", "[demo][cli]") {
  ScratchDir dir;
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--scenario teapot --seed 1", "teapot"},
      {"--scenario mug --seed 1 --duration -5", "duration"},
      {"--scenario mug --seed 1 --duration 0", "duration"},
      {"--scenario mug --seed 1 --rate -100", "rate"},
      {"--scenario mug --seed 1 --rate 0", "rate"},
      {"--scenario mug --seed 1 --outliers 0.6", "outlier"},
      {"--scenario mug --seed 1 --outliers -0.1", "outlier"},
      {"--scenario mug --seed 1 --dimensions 0.1,-0.2", "mug height"},
      {"--scenario container --seed 1 --dimensions 0.1,0.2", "dimensions"},
      {"--scenario mesh --seed 1", "region"},
      {"--scenario mesh --seed 1 --region missing.ply", "missing.ply"},
      {"--scenario wrist --seed 1 --body-height 7", "height"},
      {"--scenario wrist --seed 1 --dimensions 0.1,0.1", "body-height"},
  };
  for (const auto& [args, word] : cases) {
    INFO(args);
    const auto r = run_workspan("simulate " + args + " -o out.csv --truth t.ply", dir.path());
    CHECK(r.exit_code == 1);
    CHECK_THAT(r.err, StartsWith("workspan: error: ") && Contains(word));
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
    CHECK(dir.file_count() == 0);
  }
  CHECK(run_workspan("simulate --scenario mug -o out.csv", dir.path()).exit_code == 2);  // no seed
}

TEST_CASE("demo: a shipped dataset regenerates byte for byte with its command", "[demo][cli]") {
  // The command as scripts/make-datasets.sh (and datasets/README.md) records it.
  const std::string script = read_text(workspan::test::source_path("scripts/make-datasets.sh"));
  const std::string marker = "\"$workspan\" simulate --scenario mug ";
  const auto at = script.find(marker);
  REQUIRE(at != std::string::npos);
  const auto end = script.find('\n', at);
  const std::string args = script.substr(at + 12, end - at - 12);  // after "$workspan"
  REQUIRE_THAT(args, StartsWith("simulate --scenario mug ") && Contains("-o mug_demo.csv"));
  ScratchDir dir;
  REQUIRE(run_workspan(args, dir.path()).exit_code == 0);
  CHECK(read_text(dir / "mug_demo.csv") ==
        read_text(workspan::test::source_path("datasets/mug_demo.csv")));
  CHECK(read_text(dir / "mug_truth.ply") ==
        read_text(workspan::test::source_path("datasets/mug_truth.ply")));
}

TEST_CASE("demo: the tremor's spectrum peaks between 8 and 12 Hz", "[demo]") {
  SimulationOptions o = short_run("container");
  o.resolution = 0.0;
  const Demonstration with = simulate(o);
  o.tip_radius = o.tip_radius + std::sqrt(3.0) * o.tremor;  // same wall margin, same targets
  o.tremor = 0.0;
  const Demonstration without = simulate(o);
  const Eigen::VectorXd x = with.positions.col(0) - without.positions.col(0);
  double best_power = 0.0, best_frequency = 0.0;
  for (double f = 0.5; f <= 60.0; f += 0.25) {
    double re = 0.0, im = 0.0;
    for (Eigen::Index k = 0; k < x.size(); ++k) {
      re += x[k] * std::cos(2.0 * std::numbers::pi * f * with.t[k]);
      im += x[k] * std::sin(2.0 * std::numbers::pi * f * with.t[k]);
    }
    if (re * re + im * im > best_power) {
      best_power = re * re + im * im;
      best_frequency = f;
    }
  }
  CHECK(best_frequency >= 8.0);
  CHECK(best_frequency <= 12.0);
}

TEST_CASE("demo: the hypertonic elbow extends less the higher the shoulder lifts", "[demo]") {
  const ArmModel m = arm_preset("hypertonic");
  JointAngles low = m.rest, high = m.rest;
  low[kShoulderFlexion] = m.lower[kShoulderFlexion];
  low[kShoulderAbduction] = m.lower[kShoulderAbduction];
  high[kShoulderFlexion] = m.upper[kShoulderFlexion];
  high[kShoulderAbduction] = m.upper[kShoulderAbduction];
  CHECK(shoulder_elevation(m, high) > shoulder_elevation(m, low) + 5 * kDeg);
  CHECK(elbow_flexion_floor(m, high) > elbow_flexion_floor(m, low) + 10 * kDeg);
  high[kElbowFlexion] = m.lower[kElbowFlexion];  // try to extend fully
  CHECK(constrain(m, high)[kElbowFlexion] == Approx(elbow_flexion_floor(m, high)));
  CHECK(!within_limits(m, high));
  // The healthy arm has no such coupling.
  const ArmModel healthy = arm_preset("healthy");
  CHECK(elbow_flexion_floor(healthy, healthy.upper) == healthy.lower[kElbowFlexion]);
}
