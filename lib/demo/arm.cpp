// SPDX-License-Identifier: GPL-3.0-or-later
#include "demo/arm.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "common/error.h"
#include "common/format.h"
#include "demo/random.h"

namespace workspan::demo {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

Eigen::Matrix3d rot_x(double a) {
  Eigen::Matrix3d r;
  r << 1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a);
  return r;
}
Eigen::Matrix3d rot_y(double a) {
  Eigen::Matrix3d r;
  r << std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a);
  return r;
}
Eigen::Matrix3d rot_z(double a) {
  Eigen::Matrix3d r;
  r << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
  return r;
}

JointAngles degrees(double sf, double sa, double sr, double ef, double pr, double wf, double wd,
                    double grip) {
  JointAngles q;
  q << sf * kDeg, sa * kDeg, sr * kDeg, ef * kDeg, pr * kDeg, wf * kDeg, wd * kDeg, grip;
  return q;
}

// Every joint but `free` held at the rest posture.
void fix_all_but(ArmModel& m, std::initializer_list<int> free) {
  for (int j = 0; j < kArmJoints; ++j) {
    if (std::find(free.begin(), free.end(), j) == free.end()) m.lower[j] = m.upper[j] = m.rest[j];
  }
}

}  // namespace

std::vector<std::string> arm_preset_names() {
  return {"healthy", "wrist", "shoulder", "hypertonic"};
}

Eigen::Vector3d device_half_extents() {
  return {0.1905, 0.0955, 0.1335};
}

Eigen::Vector3d clip_to_device(const Eigen::Vector3d& p) {
  const Eigen::Vector3d h = device_half_extents();
  return p.cwiseMax(-h).cwiseMin(h);
}

ArmPose forward_kinematics(const ArmModel& m, const JointAngles& q) {
  // Shoulder: flexion about x (forward), then abduction about y (outward, +x for the right
  // arm), then rotation about the humerus' long axis.
  const Eigen::Matrix3d upper_frame =
      rot_x(q[kShoulderFlexion]) * rot_y(-q[kShoulderAbduction]) * rot_z(q[kShoulderRotation]);
  // Elbow flexion about the humerus' x axis, pronation about the forearm's long axis.
  const Eigen::Matrix3d forearm_frame =
      upper_frame * rot_x(q[kElbowFlexion]) * rot_z(q[kPronation]);
  // Wrist flexion toward the palm (-x of the forearm frame: the palm faces medially in the
  // neutral forearm), radial deviation toward the thumb (+y).
  const Eigen::Matrix3d hand_frame =
      forearm_frame * rot_y(q[kWristFlexion]) * rot_x(q[kWristDeviation]);
  const Eigen::Vector3d down(0.0, 0.0, -1.0);
  ArmPose pose;
  pose.shoulder = m.shoulder;
  pose.elbow = pose.shoulder + m.upper_arm * (upper_frame * down);
  pose.wrist = pose.elbow + m.forearm * (forearm_frame * down);
  pose.grip = pose.wrist + q[kGripReach] * m.hand * (hand_frame * down);
  return pose;
}

double shoulder_elevation(const ArmModel& m, const JointAngles& q) {
  const ArmPose p = forward_kinematics(m, q);
  const Eigen::Vector3d d = (p.elbow - p.shoulder) / m.upper_arm;
  return std::acos(std::clamp(-d.z(), -1.0, 1.0));
}

double elbow_flexion_floor(const ArmModel& m, const JointAngles& q) {
  if (m.elbow_coupling == 0.0) return m.lower[kElbowFlexion];
  return std::min(m.upper[kElbowFlexion],
                  m.lower[kElbowFlexion] + m.elbow_coupling * shoulder_elevation(m, q));
}

JointAngles constrain(const ArmModel& m, const JointAngles& q) {
  JointAngles c = q.cwiseMax(m.lower).cwiseMin(m.upper);
  c[kElbowFlexion] = std::max(c[kElbowFlexion], elbow_flexion_floor(m, c));
  return c;
}

bool within_limits(const ArmModel& m, const JointAngles& q, double tolerance) {
  if (((q - m.lower).array() < -tolerance).any()) return false;
  if (((m.upper - q).array() < -tolerance).any()) return false;
  return q[kElbowFlexion] >= elbow_flexion_floor(m, q) - tolerance;
}

ArmModel arm_preset(const std::string& name, double body_height) {
  if (!(std::isfinite(body_height) && body_height >= 1.0 && body_height <= 2.3)) {
    throw InputError(param("simulate.body_height") + " " + format_g(body_height) +
                     " m is outside 1.0..2.3 m; give the patient's height in metres");
  }
  ArmModel m;
  m.preset = name;
  m.body_height = body_height;
  m.upper_arm = 0.186 * body_height;
  m.forearm = 0.146 * body_height;
  m.hand = 0.108 * body_height;
  // AAOS normal ranges (degrees): shoulder flexion 180 / extension 60, abduction 180
  // (adduction across the body: 30, not in the AAOS table, assumed), internal rotation 70 /
  // external 90, elbow flexion 150, pronation 80 / supination 80, wrist flexion 80 /
  // extension 70, radial deviation 20 / ulnar 30. The grip slides over 0.3..0.7 of the hand.
  m.lower = degrees(-60, -30, -90, 0, -80, -70, -30, 0.3);
  m.upper = degrees(180, 180, 70, 150, 80, 80, 20, 0.7);
  // Seated at the device: upper arm 20 degrees forward, forearm horizontal.
  m.rest = degrees(20, 10, 0, 70, 0, 0, 0, 0.5);
  if (name == "healthy") {
  } else if (name == "wrist") {
    // Scenario 2: the forearm lies on a rest; the wrist (and the fingers on the stylus) move.
    fix_all_but(m, {kWristFlexion, kWristDeviation, kGripReach});
  } else if (name == "shoulder") {
    // Scenario 3: elbow, forearm and wrist braced to the humerus; the shoulder moves over
    // the small range a seated user explores with a braced arm.
    m.rest = degrees(10, 10, 0, 90, 0, 0, 0, 0.5);
    fix_all_but(m, {kShoulderFlexion, kShoulderAbduction, kShoulderRotation, kGripReach});
    m.lower.head<3>() = degrees(0, 0, -15, 0, 0, 0, 0, 0).head<3>();
    m.upper.head<3>() = degrees(20, 20, 15, 0, 0, 0, 0, 0).head<3>();
  } else if (name == "hypertonic") {
    // Flexor synergy after stroke (Figure 1's C-shaped workspace): a stiff elbow flexed to
    // 75..100 degrees whose floor rises 2 degrees per degree of shoulder elevation (the higher
    // the arm, the less the elbow extends), a weak shoulder that barely lifts (flexion 0..5,
    // abduction 0..8) but still rotates the humerus (-22..35), a neutral forearm, a flexed
    // wrist with little motion, a cramped grip. The hand sweeps a crescent around the upper
    // arm: the workspace is C-shaped in the horizontal plane, opening toward the body.
    m.lower = degrees(0, 0, -22, 75, 0, 10, -5, 0.35);
    m.upper = degrees(5, 8, 35, 100, 0, 20, 5, 0.45);
    m.elbow_coupling = 2.0;
    m.min_speed = 0.25;
    m.max_speed = 0.7;
    m.rest = degrees(2, 4, 5, 90, 0, 15, 0, 0.4);
  } else {
    std::string names;
    for (const auto& n : arm_preset_names()) names += (names.empty() ? "" : ", ") + n;
    throw InputError("unknown arm preset '" + name + "'; use one of " + names);
  }
  m.rest = constrain(m, m.rest);

  // Place the shoulder: centre the reachable region in the device when it fits, else put the
  // rest posture's grip point at the device centre.
  Random random(0x5eed);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
  for (int i = 0; i < 4096; ++i) {
    JointAngles q;
    for (int j = 0; j < kArmJoints; ++j) q[j] = random.uniform(m.lower[j], m.upper[j]);
    // Corners of the joint box bound the reach well: push half of the draws onto the limits.
    if (i % 2 == 0) {
      for (int j = 0; j < kArmJoints; ++j) q[j] = random.uniform() < 0.5 ? m.lower[j] : m.upper[j];
    }
    const Eigen::Vector3d g = forward_kinematics(m, constrain(m, q)).grip;
    lo = lo.cwiseMin(g);
    hi = hi.cwiseMax(g);
  }
  if (((hi - lo).array() <= 2.0 * device_half_extents().array()).all()) {
    m.shoulder = -0.5 * (lo + hi);
  } else {
    m.shoulder = -forward_kinematics(m, m.rest).grip;
  }
  return m;
}

}  // namespace workspan::demo
