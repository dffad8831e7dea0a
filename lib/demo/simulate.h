// SPDX-License-Identifier: GPL-3.0-or-later
// Simulated demonstrations (the paper's Section III: the end-effector moved by hand through
// the whole reachable range for about 45 s, sampled at the device's 1 kHz), and the ground
// truth region of each scenario, so that boundary methods can be scored.
//
// Scenarios: the objects container, mug, pot, sphere (Figure 2) and mesh (any closed mesh);
// the arm presets healthy, wrist, shoulder, hypertonic (demo/arm.h). Frame: metres, device
// base frame (demo/objects.h, demo/arm.h).
//
// A demonstration is a chain of minimum-jerk movements (Flash and Hogan 1985) toward
// targets spread over the region and biased to its limits (in the region for objects, in
// joint space for the arm), each with its own speed and an occasional pause; then
// physiological tremor (8-12 Hz, sub-millimetre), the device's position resolution, and
// optional labelled outliers (spikes). Everything is a deterministic function of the seed:
// the same options give the same samples, bit for bit.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "demo/objects.h"
#include "mesh/mesh.h"

namespace workspan::demo {

struct SimulationOptions {
  std::string scenario = "container";  ///< one of scenario_names(), or "mesh"
  std::uint64_t seed = 1;
  double duration = 45.0;     ///< seconds (the paper's demonstrations took about 45 s)
  double rate = 1000.0;       ///< Hz (the Phantom's servo rate)
  double outliers = 0.0;      ///< fraction of samples replaced by spikes, 0..0.5
  double outlier_min = 0.01;  ///< spike length range, metres
  double outlier_max = 0.05;
  double tremor = 0.1e-3;       ///< tremor amplitude per axis, metres (peak; 0 turns it off)
  double resolution = 0.03e-3;  ///< device position resolution, metres (0: no quantisation)
  double body_height = 1.75;    ///< arm scenarios: the patient's height, metres
  /// Object scenarios: dimensions in metres, empty for the defaults (demo/objects.h):
  /// container width,depth,height; mug and pot diameter,height; sphere radius.
  std::vector<double> dimensions;
  TriangleMesh region;                      ///< scenario "mesh": the closed region
  std::string region_name = "region mesh";  ///< names the mesh in error messages
  /// Object scenarios: the stylus tip's radius, metres. Its centre (the recorded point)
  /// stays this far from the object's walls.
  double tip_radius = 2e-3;
};

struct Demonstration {
  Eigen::VectorXd t;           ///< #S sample times, seconds (k / rate)
  Eigen::MatrixX3d positions;  ///< #S by 3 end-effector positions, metres, device frame
  std::vector<bool> outlier;   ///< #S: true for an injected spike
  /// Arm scenarios: #S by kArmJoints postures (demo/arm.h) before tremor; empty for objects.
  Eigen::MatrixXd joints;
};

/// The scenarios simulate() knows ("mesh" also, given options.region).
std::vector<std::string> scenario_names();

/// The object region of an object scenario (container, mug, pot, sphere, mesh) with
/// options.dimensions or the defaults. Throws InputError for another scenario, a wrong
/// number of dimensions, or a mesh region that is not closed.
ObjectRegion object_region(const SimulationOptions& options);

/// Simulate a demonstration. Throws InputError for an unknown scenario, a duration or rate
/// that is not positive (or more than 10^8 samples), outliers outside [0, 0.5], bad
/// dimensions, or a mesh region that is not closed.
Demonstration simulate(const SimulationOptions& options);

/// How a ground truth was made.
struct TruthReport {
  std::string method;   ///< "analytic box", "analytic cylinder (128-gon)", "alpha wrap" ...
  double volume = 0.0;  ///< enclosed volume of the mesh, m^3
  double analytic_volume = 0.0;  ///< objects: the exact volume; arm: 0
  int joint_samples = 0;         ///< arm: postures sampled
  double alpha = 0.0;            ///< arm: alpha wrap alpha, metres
  double offset = 0.0;           ///< arm: alpha wrap offset, metres
};

/// The ground-truth region of a scenario as a closed, outward-oriented mesh: analytic for
/// the objects; for the arm presets an alpha wrap (boundary/boundary.h) of a dense sampling
/// of joint space, clipped to the device. `options` supplies dimensions, body height and the
/// mesh region; options.scenario is ignored. `report` (optional) says how it was made.
TriangleMesh scenario_truth(const std::string& scenario, const SimulationOptions& options = {},
                            TruthReport* report = nullptr);

/// Arm scenarios: the end-effector positions of `count` postures drawn over the preset's
/// joint space (half of them biased onto the limits), clipped to the device: the point set
/// the arm truth wraps. Deterministic. Throws InputError for a scenario that is not an arm.
Eigen::MatrixX3d arm_reach_samples(const std::string& scenario, int count,
                                   const SimulationOptions& options = {});

}  // namespace workspan::demo
