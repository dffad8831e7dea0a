// SPDX-License-Identifier: GPL-3.0-or-later
// An upper-limb kinematic model: the patient side of the paper's Section IV (the master
// workspace is whatever the patient's arm can reach while holding the device).
//
// Seven joints, right arm: shoulder flexion/extension, abduction/adduction and
// internal/external rotation, elbow flexion, forearm pronation/supination, wrist
// flexion/extension and radial/ulnar deviation. Segment lengths from body height H
// (Winter, Biomechanics and Motor Control of Human Movement: upper arm 0.186 H, forearm
// 0.146 H, hand 0.108 H); normal ranges of motion from the AAOS. The end-effector is the
// point where the fingers close on the device's stylus, a fraction of the hand length
// from the wrist centre, which the fingers vary (kGripReach).
//
// Frame: metres, the device base frame (origin at the centre of the Phantom Premium 1.5A's
// 381 x 267 x 191 mm workspace, x to the user's right, y forward, z up). The patient sits
// behind the device. The shoulder is placed so that the preset's reachable region is centred
// in the device workspace when it fits there (wrist, shoulder, hypertonic), else so that
// the rest posture puts the end-effector at the workspace centre (healthy).
//
// Zero posture: arm hanging, elbow straight, forearm neutral (thumb forward), wrist straight.
// Positive angles: flexion, abduction, internal rotation, elbow flexion, pronation, wrist
// flexion, radial deviation.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace workspan::demo {

enum ArmJoint : int {
  kShoulderFlexion = 0,
  kShoulderAbduction,
  kShoulderRotation,
  kElbowFlexion,
  kPronation,
  kWristFlexion,
  kWristDeviation,
  kGripReach,  ///< where the fingers hold the stylus, a fraction of the hand length
  kArmJoints
};

/// A posture: joint angles in radians in ArmJoint order, and kGripReach, the distance from
/// the wrist centre to the grip point as a fraction of the hand length. Finger motion slides
/// the stylus along the hand; without it a wrist-only or shoulder-only arm would reach a
/// surface (every joint rotates about one centre), not a volume.
using JointAngles = Eigen::Matrix<double, kArmJoints, 1>;

struct ArmModel {
  std::string preset;         ///< healthy, wrist, shoulder or hypertonic
  double body_height = 1.75;  ///< H, metres
  double upper_arm = 0.0;     ///< 0.186 H: shoulder to elbow centre
  double forearm = 0.0;       ///< 0.146 H: elbow to wrist centre
  double hand = 0.0;          ///< 0.108 H: wrist centre to fingertip
  JointAngles lower;          ///< joint limits, radians
  JointAngles upper;
  JointAngles rest;  ///< a comfortable posture inside the limits
  /// Hypertonic elbow: the elbow cannot extend below
  /// lower[kElbowFlexion] + elbow_coupling * elevation (radians per radian), elevation being
  /// the angle between the upper arm and the downward vertical.
  double elbow_coupling = 0.0;
  Eigen::Vector3d shoulder = Eigen::Vector3d::Zero();  ///< shoulder centre, device frame
  /// Joint speed of the demonstrations' movements, radians per second: each movement draws
  /// its mean speed uniformly from this range (hypertonic arms move slowly).
  double min_speed = 0.4, max_speed = 1.2;
};

/// The joint centres and the end-effector for one posture, device frame, metres.
struct ArmPose {
  Eigen::Vector3d shoulder, elbow, wrist, grip;
};

/// The arm presets: healthy (AAOS normal ranges), wrist (forearm fixed, Scenario 2),
/// shoulder (elbow, forearm and wrist fixed to the humerus, Scenario 3), hypertonic (a
/// flexed, stiff elbow whose extension shrinks as the shoulder lifts: Figure 1). Throws
/// InputError for an unknown name or a body height outside 1.0..2.3 m.
ArmModel arm_preset(const std::string& name, double body_height = 1.75);

/// The arm preset names.
std::vector<std::string> arm_preset_names();

/// Forward kinematics of `q` (radians) for `model`.
ArmPose forward_kinematics(const ArmModel& model, const JointAngles& q);

/// Angle between the upper arm and the downward vertical (radians) for posture q.
double shoulder_elevation(const ArmModel& model, const JointAngles& q);

/// Smallest elbow flexion the model allows at posture q (the hypertonic coupling).
double elbow_flexion_floor(const ArmModel& model, const JointAngles& q);

/// q clamped into the joint limits and the elbow coupling (a stiff muscle stops the joint).
JointAngles constrain(const ArmModel& model, const JointAngles& q);

/// True when q is within the limits and the coupling, up to `tolerance` radians.
bool within_limits(const ArmModel& model, const JointAngles& q, double tolerance = 1e-12);

/// The Phantom Premium 1.5A workspace in the device frame: half-extents 0.1905 (x, width),
/// 0.0955 (y, depth), 0.1335 (z, height) metres about the origin.
Eigen::Vector3d device_half_extents();

/// p clamped into the device workspace (the device's mechanical stops).
Eigen::Vector3d clip_to_device(const Eigen::Vector3d& p);

}  // namespace workspan::demo
