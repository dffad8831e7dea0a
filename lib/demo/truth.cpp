// SPDX-License-Identifier: GPL-3.0-or-later
// Ground truths: analytic meshes for the objects, an alpha wrap of the reachable set for
// the arm presets.
#include <algorithm>

#include "boundary/boundary.h"
#include "common/error.h"
#include "demo/arm.h"
#include "demo/objects.h"
#include "demo/random.h"
#include "demo/simulate.h"
#include "mesh/exact/measures.h"

namespace workspan::demo {

namespace {

// The arm truth: this many postures, wrapped with alpha = diagonal / 40 and offset =
// diagonal / 2000 (finer than boundary's defaults: a reference should follow the shape
// closely; at 2 x 10^5 samples the sampling gaps stay below alpha).
constexpr int kTruthPostures = 200'000;
constexpr double kTruthAlphaFraction = 1.0 / 40.0;
constexpr double kTruthOffsetFraction = 1.0 / 2000.0;

bool is_arm(const std::string& scenario) {
  const auto names = arm_preset_names();
  return std::find(names.begin(), names.end(), scenario) != names.end();
}

}  // namespace

Eigen::MatrixX3d arm_reach_samples(const std::string& scenario, int count,
                                   const SimulationOptions& options) {
  if (!is_arm(scenario)) {
    throw InputError("scenario '" + scenario +
                     "' is not an arm preset (healthy, wrist, shoulder, hypertonic)");
  }
  const ArmModel m = arm_preset(scenario, options.body_height);
  Random random(0x7a0b1e5eedULL);  // fixed: the truth does not depend on the demonstration's seed
  Eigen::MatrixX3d P(count, 3);
  for (int i = 0; i < count; ++i) {
    JointAngles q;
    for (int j = 0; j < kArmJoints; ++j) {
      // Half of the postures put each joint on one of its limits with probability 1/2: the
      // boundary of the reachable set is made of such postures.
      const bool at_limit = (i % 2 == 0) && random.uniform() < 0.5;
      q[j] = at_limit ? (random.uniform() < 0.5 ? m.lower[j] : m.upper[j])
                      : random.uniform(m.lower[j], m.upper[j]);
    }
    P.row(i) = clip_to_device(forward_kinematics(m, constrain(m, q)).grip).transpose();
  }
  return P;
}

TriangleMesh scenario_truth(const std::string& scenario, const SimulationOptions& options,
                            TruthReport* report) {
  TruthReport r;
  TriangleMesh mesh;
  if (is_arm(scenario)) {
    const Eigen::MatrixX3d P = arm_reach_samples(scenario, kTruthPostures, options);
    BoundaryOptions b;
    b.method = BoundaryMethod::AlphaWrap;
    const double diagonal = bounding_box_diagonal(P);
    b.wrap_alpha = kTruthAlphaFraction * diagonal;
    b.wrap_offset = kTruthOffsetFraction * diagonal;
    const Boundary wrap = compute_boundary(P, b);
    mesh = wrap.mesh;
    r.method = "alpha wrap of the reachable set";
    r.joint_samples = kTruthPostures;
    r.alpha = wrap.alpha;
    r.offset = wrap.offset;
  } else {
    SimulationOptions o = options;
    o.scenario = scenario;
    const ObjectRegion region = object_region(o);
    switch (region.shape) {
      case ObjectShape::Box:
        r.method = "analytic box";
        break;
      case ObjectShape::Cylinder:
        r.method = "analytic cylinder (128-gon prism)";
        break;
      case ObjectShape::Sphere:
        r.method = "analytic sphere (icosphere, 5 subdivisions)";
        break;
      case ObjectShape::Mesh:
        r.method = "the region mesh";
        break;
    }
    mesh = region_mesh(region);
    r.analytic_volume = region_volume(region);
  }
  r.volume = volume(mesh);
  if (report) *report = r;
  return mesh;
}

}  // namespace workspan::demo
