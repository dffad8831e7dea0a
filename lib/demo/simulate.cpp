// SPDX-License-Identifier: GPL-3.0-or-later
#include "demo/simulate.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <numeric>

#include "common/error.h"
#include "common/format.h"
#include "demo/arm.h"
#include "demo/objects.h"
#include "demo/random.h"
#include "mesh/check.h"
#include "mesh/exact/measures.h"

namespace workspan::demo {

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr Eigen::Index kMaxSamples = 4'000'000;  // 67 min at 1 kHz, a few seconds to simulate

bool is_arm(const std::string& scenario) {
  const auto names = arm_preset_names();
  return std::find(names.begin(), names.end(), scenario) != names.end();
}

std::string joined_names() {
  std::string names;
  for (const auto& n : scenario_names()) names += (names.empty() ? "" : ", ") + n;
  return names + ", mesh (with a region mesh)";
}

// One minimum-jerk movement (Flash and Hogan 1985): x(s) = a + (b - a)(10 s^3 - 15 s^4 + 6 s^5),
// s = (t - start) / duration, followed by a pause at b until the next movement starts.
struct Movement {
  Eigen::VectorXd from, to;
  double start = 0.0, duration = 1.0;
};

double min_jerk(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * s * (10.0 + s * (-15.0 + 6.0 * s));
}

// The movements up to time `duration`, each toward next_target(), with a duration from
// duration_of(from, to) and, now and then, a pause at the target.
template <class NextTarget, class DurationOf>
std::vector<Movement> plan_movements(const Eigen::VectorXd& home, double duration, Random& random,
                                     NextTarget&& next_target, DurationOf&& duration_of) {
  std::vector<Movement> plan;
  Eigen::VectorXd at = home;
  double t = 0.0;
  while (t <= duration) {
    Movement m;
    m.from = at;
    m.to = next_target(at);
    m.start = t;
    m.duration = duration_of(m.from, m.to);
    t += m.duration;
    // People dwell at the limits they reach, irregularly.
    if (random.uniform() < 0.3) t += random.uniform(0.05, 0.6);
    at = m.to;
    plan.push_back(std::move(m));
  }
  return plan;
}

// Sample the plan at times k / rate (k = 0..count-1): #count by dim.
Eigen::MatrixXd sample_plan(const std::vector<Movement>& plan, Eigen::Index count, double rate) {
  const Eigen::Index dim = plan.front().from.size();
  Eigen::MatrixXd X(count, dim);
  std::size_t m = 0;
  for (Eigen::Index k = 0; k < count; ++k) {
    const double t = static_cast<double>(k) / rate;
    while (m + 1 < plan.size() && plan[m + 1].start <= t) ++m;
    const Movement& mv = plan[m];
    const double s = min_jerk((t - mv.start) / mv.duration);
    X.row(k) = (mv.from + s * (mv.to - mv.from)).transpose();
  }
  return X;
}

// Physiological tremor (8-12 Hz, METHOD.md): per axis two components whose frequencies
// wander within the band and whose amplitudes wax and wane; each is at most amplitude / 2,
// so |tremor| <= amplitude on every axis. A function of t alone, so every rate samples the
// same signal.
struct Tremor {
  struct Component {
    double amplitude, frequency, wander_rate, wander_depth, phase, envelope_rate, envelope_phase;
  };
  std::array<std::array<Component, 2>, 3> axes{};

  Tremor(double amplitude, Random& random) {
    for (auto& axis : axes) {
      for (auto& c : axis) {
        c.amplitude = 0.5 * amplitude;
        c.frequency = random.uniform(9.0, 11.0);
        c.wander_rate = random.uniform(0.1, 0.3);  // Hz
        // Instantaneous frequency f + depth * rate * cos(...): stays within 8..12 Hz.
        c.wander_depth = random.uniform(0.0, 0.9) / c.wander_rate;
        c.phase = random.uniform(0.0, kTwoPi);
        c.envelope_rate = random.uniform(0.1, 0.5);
        c.envelope_phase = random.uniform(0.0, kTwoPi);
      }
    }
  }

  Eigen::Vector3d operator()(double t) const {
    Eigen::Vector3d v;
    for (int a = 0; a < 3; ++a) {
      double sum = 0.0;
      for (const Component& c : axes[a]) {
        const double envelope =
            0.7 + 0.3 * std::sin(kTwoPi * c.envelope_rate * t + c.envelope_phase);
        const double phase = kTwoPi * c.frequency * t +
                             c.wander_depth * std::sin(kTwoPi * c.wander_rate * t) + c.phase;
        sum += c.amplitude * envelope * std::sin(phase);
      }
      v[a] = sum;
    }
    return v;
  }
};

// Round to the device's resolution. When the step is a whole number of nanometres the
// result is computed as (k * step_nm) / 1e9, the double nearest the exact decimal, so
// files show short numbers (0.01203, not 0.012029999999999999).
double quantise(double x, double step) {
  if (step <= 0.0) return x;
  const double k = std::round(x / step);
  const double step_nm = std::round(step * 1e9);
  if (std::abs(step_nm - step * 1e9) < 1e-6 && std::abs(k * step_nm) < 0x1.0p52) {
    return (k * step_nm) / 1e9;
  }
  return k * step;
}

Eigen::Vector3d random_direction(Random& random) {
  Eigen::Vector3d d;
  do {
    d << random.normal(), random.normal(), random.normal();
  } while (d.norm() < 1e-9);
  return d.normalized();
}

// A target inside the region, at least `margin` from the walls, biased to the limits: six
// in ten are pushed to within 8 % of the region's size from a wall (a person exploring a
// container presses into its walls and corners).
Eigen::Vector3d object_target(const ObjectRegion& r, double margin, Random& random) {
  const auto near_wall = [&](double extent) {
    return extent - margin - random.uniform(0.0, 0.08) * extent;
  };
  const bool push = random.uniform() < 0.6;
  switch (r.shape) {
    case ObjectShape::Box: {
      const Eigen::Vector3d h = 0.5 * r.box_size;
      Eigen::Vector3d p;
      for (int a = 0; a < 3; ++a) p[a] = random.uniform(-1.0, 1.0) * (h[a] - margin);
      if (push) {
        for (int a = 0; a < 3; ++a) {
          if (a == 0 || random.uniform() < 0.4) {
            const int axis = static_cast<int>(random.below(3));
            p[axis] = (p[axis] < 0 ? -1.0 : 1.0) * near_wall(h[axis]);
          }
        }
      }
      return p;
    }
    case ObjectShape::Cylinder: {
      const double h = 0.5 * r.height;
      // Uniform in the disc: radius sqrt(u).
      double rho = std::sqrt(random.uniform()) * (r.radius - margin);
      const double angle = random.uniform(0.0, kTwoPi);
      double z = random.uniform(-1.0, 1.0) * (h - margin);
      if (push) {
        const double u = random.uniform();
        if (u < 0.6 || u >= 0.85) rho = near_wall(r.radius);
        if (u >= 0.6) z = (z < 0 ? -1.0 : 1.0) * near_wall(h);
      }
      return {rho * std::cos(angle), rho * std::sin(angle), z};
    }
    case ObjectShape::Sphere: {
      const double rho =
          push ? near_wall(r.radius) : std::cbrt(random.uniform()) * (r.radius - margin);
      return rho * random_direction(random);
    }
    case ObjectShape::Mesh:
      break;
  }
  return Eigen::Vector3d::Zero();
}

// Mesh regions: targets from a pool of candidates inside the mesh (at least `margin` from
// its surface), preferring the ones near the surface; each movement's straight path must
// stay inside (the mesh may be non-convex), checked at 24 points along it.
class MeshTargets {
 public:
  MeshTargets(const ObjectRegion& r, double margin, Random& random) : region_(r), margin_(margin) {
    const Eigen::Matrix<double, 2, 3> b = region_bounds(r);
    for (int round = 0; round < 20 && pool_.rows() < 2000; ++round) {
      Eigen::MatrixX3d C(4096, 3);
      for (Eigen::Index i = 0; i < C.rows(); ++i) {
        for (int a = 0; a < 3; ++a) C(i, a) = random.uniform(b(0, a), b(1, a));
      }
      const std::vector<bool> in = contains(r, C, margin);
      std::vector<Eigen::Index> keep;
      for (Eigen::Index i = 0; i < C.rows(); ++i) {
        if (in[static_cast<std::size_t>(i)]) keep.push_back(i);
      }
      Eigen::MatrixX3d grown(pool_.rows() + static_cast<Eigen::Index>(keep.size()), 3);
      grown.topRows(pool_.rows()) = pool_;
      for (std::size_t k = 0; k < keep.size(); ++k)
        grown.row(pool_.rows() + static_cast<Eigen::Index>(k)) = C.row(keep[k]);
      pool_ = grown;
    }
    if (pool_.rows() < 16) {
      // The name of a mesh region says what it is and quotes the file ("region mesh 'a.off'").
      throw InputError(r.name + " is too thin for a " + std::to_string(margin * 1e3) +
                       " mm stylus tip: almost no point fits inside it; check its units (metres)");
    }
    // Distance to the surface orders the pool: the first fifth lies nearest the walls.
    const Eigen::MatrixX3d S =
        r.query ? closest_points(*r.query, pool_) : closest_points(r.mesh, pool_);
    std::vector<Eigen::Index> order(static_cast<std::size_t>(pool_.rows()));
    std::iota(order.begin(), order.end(), 0);
    const Eigen::VectorXd dist = (pool_ - S).rowwise().norm();
    std::stable_sort(order.begin(), order.end(),
                     [&](Eigen::Index a, Eigen::Index b2) { return dist[a] < dist[b2]; });
    Eigen::MatrixX3d sorted(pool_.rows(), 3);
    for (std::size_t k = 0; k < order.size(); ++k)
      sorted.row(static_cast<Eigen::Index>(k)) = pool_.row(order[k]);
    pool_ = sorted;
    centre_ = pool_.row(pool_.rows() - 1).transpose();  // the deepest point: the start
  }

  const Eigen::Vector3d& centre() const { return centre_; }

  Eigen::Vector3d next(const Eigen::Vector3d& from, Random& random) const {
    const Eigen::Index n = pool_.rows();
    for (int attempt = 0; attempt < 64; ++attempt) {
      const bool near = random.uniform() < 0.6;
      const auto span = static_cast<std::uint64_t>(near ? std::max<Eigen::Index>(1, n / 5) : n);
      const Eigen::Vector3d to =
          pool_.row(static_cast<Eigen::Index>(random.below(span))).transpose();
      Eigen::MatrixX3d path(24, 3);
      for (int k = 0; k < 24; ++k)
        path.row(k) = (from + (to - from) * ((k + 1) / 25.0)).transpose();
      const std::vector<bool> in = contains(region_, path, margin_);
      if (std::all_of(in.begin(), in.end(), [](bool b2) { return b2; })) return to;
    }
    return from;  // nowhere to go from here in a straight line: stay (a pause)
  }

 private:
  const ObjectRegion& region_;
  double margin_;
  Eigen::MatrixX3d pool_;
  Eigen::Vector3d centre_ = Eigen::Vector3d::Zero();
};

void validate(const SimulationOptions& o) {
  const auto finite_positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!finite_positive(o.duration)) {
    throw InputError(param("simulate.duration") + " " + format_g(o.duration) +
                     " s is not a positive number of seconds; give e.g. " +
                     param("simulate.duration") + " 45");
  }
  if (!finite_positive(o.rate)) {
    throw InputError(param("simulate.rate") + " " + format_g(o.rate) +
                     " Hz is not a positive number; give e.g. " + param("simulate.rate") + " 1000");
  }
  const double samples = std::round(o.duration * o.rate);
  if (samples < 2.0) {
    throw InputError("duration x rate gives " + format_g(samples) +
                     " samples; a demonstration needs at least 2, raise " +
                     param("simulate.duration") + " or " + param("simulate.rate"));
  }
  if (samples > static_cast<double>(kMaxSamples)) {
    throw InputError("duration x rate gives " + format_g(samples, 12) + " samples, more than " +
                     std::to_string(kMaxSamples) + "; lower " + param("simulate.duration") +
                     " or " + param("simulate.rate"));
  }
  if (!(std::isfinite(o.outliers) && o.outliers >= 0.0 && o.outliers <= 0.5)) {
    throw InputError(param("simulate.outliers") + " " + format_g(o.outliers) +
                     " is outside [0, 0.5]; give e.g. " + param("simulate.outliers") + " 0.01");
  }
  if (!(finite_positive(o.outlier_min) && std::isfinite(o.outlier_max) &&
        o.outlier_max >= o.outlier_min)) {
    throw InputError("outlier spike lengths must satisfy 0 < min <= max (metres)");
  }
  if (!(std::isfinite(o.tremor) && o.tremor >= 0.0 && o.tremor < 0.01)) {
    throw InputError(param("simulate.tremor") + " " + format_g(o.tremor) +
                     " m is outside [0, 0.01); physiological tremor is below 1 mm");
  }
  // 0: no rounding; otherwise at least a nanometre, so that positions / resolution stays finite.
  if (!(std::isfinite(o.resolution) && (o.resolution == 0.0 || o.resolution >= 1e-9) &&
        o.resolution < 0.01)) {
    throw InputError(param("simulate.resolution") + " " + format_g(o.resolution) +
                     " m is outside {0} and [1e-9, 0.01); the Phantom's is about 0.03 mm");
  }
  if (!(std::isfinite(o.tip_radius) && o.tip_radius >= 0.0)) {
    throw InputError("stylus tip radius must be a non-negative number of metres");
  }
}

// Arm: a target posture, each free joint drawn near one of its limits with probability
// 0.35 (within 10 % of its range), else uniformly; the elbow coupling applied. Targets whose
// grip point lies outside the device are redrawn (up to 200 times): the device's stops are
// where the demonstrator's exploration ends.
JointAngles arm_target(const ArmModel& m, Random& random) {
  JointAngles q = m.rest;
  for (int attempt = 0; attempt < 200; ++attempt) {
    for (int j = 0; j < kArmJoints; ++j) {
      const double lo = m.lower[j], hi = m.upper[j];
      if (hi <= lo) {
        q[j] = lo;
        continue;
      }
      const double u = random.uniform();
      if (u < 0.175) {
        q[j] = lo + random.uniform(0.0, 0.1) * (hi - lo);
      } else if (u < 0.35) {
        q[j] = hi - random.uniform(0.0, 0.1) * (hi - lo);
      } else {
        q[j] = random.uniform(lo, hi);
      }
    }
    q = constrain(m, q);
    const Eigen::Vector3d g = forward_kinematics(m, q).grip;
    if ((g.cwiseAbs() - device_half_extents()).maxCoeff() <= 0.0) break;
  }
  return q;
}

}  // namespace

std::vector<std::string> scenario_names() {
  return {"container", "mug", "pot", "sphere", "healthy", "wrist", "shoulder", "hypertonic"};
}

ObjectRegion object_region(const SimulationOptions& o) {
  const auto& d = o.dimensions;
  const auto need = [&](std::size_t n, const char* what) {
    if (!d.empty() && d.size() != n) {
      throw InputError("scenario '" + o.scenario + "' takes " + std::to_string(n) + " " +
                       param("simulate.dimensions") + " (" + what + ", metres); got " +
                       std::to_string(d.size()));
    }
    return !d.empty();
  };
  if (o.scenario == "container") {
    return need(3, "width,depth,height") ? container_region(d[0], d[1], d[2]) : container_region();
  }
  if (o.scenario == "mug")
    return need(2, "diameter,height") ? mug_region(d[0], d[1]) : mug_region();
  if (o.scenario == "pot")
    return need(2, "diameter,height") ? pot_region(d[0], d[1]) : pot_region();
  if (o.scenario == "sphere") return need(1, "radius") ? sphere_region(d[0]) : sphere_region();
  if (o.scenario == "mesh") {
    // The mesh is the region, at its own size: the dimensions were ignored without a word.
    if (!d.empty()) {
      throw InputError(param("simulate.dimensions") +
                       " sets the size of a built-in object; the scenario 'mesh' has the size of "
                       "its region mesh: leave the flag out, or scale the mesh");
    }
    if (o.region.V.rows() == 0) {
      throw InputError("scenario 'mesh' needs a closed region mesh (" + param("simulate.region") +
                       " FILE)");
    }
    return mesh_region(o.region, o.region_name);
  }
  throw InputError("unknown scenario '" + o.scenario + "'; use one of " + joined_names());
}

Demonstration simulate(const SimulationOptions& o) {
  validate(o);
  const auto count = static_cast<Eigen::Index>(std::round(o.duration * o.rate));
  Random root(o.seed);
  // Independent streams, so that e.g. the outlier count does not change the trajectory.
  Random plan_random(root.fork()), tremor_random(root.fork()), outlier_random(root.fork());

  Demonstration demo;
  demo.t.resize(count);
  for (Eigen::Index k = 0; k < count; ++k) demo.t[k] = static_cast<double>(k) / o.rate;

  if (is_arm(o.scenario)) {
    if (!o.dimensions.empty()) {
      throw InputError(param("simulate.dimensions") + " sets an object's size; the arm scenario '" +
                       o.scenario + "' takes " + param("simulate.body_height") + " instead");
    }
    const ArmModel m = arm_preset(o.scenario, o.body_height);
    // Mean joint speeds from the model's range (23..69 degrees/s by default; the grip reach
    // counts as if one unit of hand fraction were two radians).
    const auto duration_of = [&](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
      Eigen::VectorXd d = (b - a).cwiseAbs();
      d[kGripReach] *= 2.0;
      return std::max(0.3, d.maxCoeff() / plan_random.uniform(m.min_speed, m.max_speed));
    };
    const auto next = [&](const Eigen::VectorXd&) -> Eigen::VectorXd {
      return arm_target(m, plan_random);
    };
    const auto plan = plan_movements(m.rest, o.duration, plan_random, next, duration_of);
    demo.joints = sample_plan(plan, count, o.rate);
    demo.positions.resize(count, 3);
    for (Eigen::Index k = 0; k < count; ++k) {
      // Between two valid postures the coupling may bind: the stiff elbow stops the joint.
      const JointAngles q = constrain(m, demo.joints.row(k).transpose());
      demo.joints.row(k) = q.transpose();
      demo.positions.row(k) = forward_kinematics(m, q).grip.transpose();
    }
  } else {
    // The arm's height means nothing to an object (a NaN given for it was taken silently).
    if (o.body_height != SimulationOptions{}.body_height) {
      throw InputError(param("simulate.body_height") + " = " + format_g(o.body_height, 6) +
                       " sets an arm's height; the object scenario '" + o.scenario + "' takes " +
                       param("simulate.dimensions") + " instead");
    }
    const ObjectRegion region = object_region(o);
    const double margin = o.tip_radius + std::sqrt(3.0) * o.tremor + o.resolution;
    const Eigen::Matrix<double, 2, 3> b = region_bounds(region);
    const double size = (b.row(1) - b.row(0)).maxCoeff();
    // A boundary spans at most kMaxBoundaryExtent (mesh/check.h; a mesh region is checked so
    // when read): a sphere of 1e308 m gave samples of 3e301 m, a container of 1e200 m samples
    // within 0.1 mm of its corner, each with exit 0.
    if (const double across = (b.row(1) - b.row(0)).stableNorm(); !(across <= kMaxBoundaryExtent)) {
      throw InputError("region '" + region.name + "' spans " + format_g(across) +
                       " m (its bounding box's diagonal), more than the " +
                       format_g(kMaxBoundaryExtent) +
                       " m a boundary may span; check its size in metres (" +
                       param("simulate.dimensions") + ")");
    }
    if ((b.row(1) - b.row(0)).minCoeff() <= 2.0 * margin) {
      // A mesh region's name is already a phrase that quotes the file (region_name).
      const bool mesh = region.shape == ObjectShape::Mesh;
      throw InputError(
          (mesh ? region.name : "region '" + region.name + "'") +
          " is thinner than the stylus tip and its tremor (" + format_g(2e3 * margin) +
          " mm across); check its size in metres (" +
          (mesh ? std::string("the coordinates of the mesh") : param("simulate.dimensions")) + ")");
    }
    // Mean speeds of 0.25..1 region sizes per second (0.08..0.3 m/s in the container).
    const auto duration_of = [&](const Eigen::VectorXd& a, const Eigen::VectorXd& b2) {
      // (A plain loop: GCC 12 misreads Eigen's packet loads on a 3-vector as out of bounds.)
      double d2 = 0.0;
      for (Eigen::Index i = 0; i < a.size(); ++i) d2 += (b2[i] - a[i]) * (b2[i] - a[i]);
      return std::max(0.25, std::sqrt(d2) / (size * plan_random.uniform(0.25, 1.0)));
    };
    std::vector<Movement> plan;
    if (region.shape == ObjectShape::Mesh) {
      const MeshTargets targets(region, margin, plan_random);
      const auto next = [&](const Eigen::VectorXd& at) -> Eigen::VectorXd {
        return targets.next(at, plan_random);
      };
      plan = plan_movements(targets.centre(), o.duration, plan_random, next, duration_of);
    } else {
      const auto next = [&](const Eigen::VectorXd&) -> Eigen::VectorXd {
        return object_target(region, margin, plan_random);
      };
      plan = plan_movements(Eigen::Vector3d::Zero(), o.duration, plan_random, next, duration_of);
    }
    demo.positions = sample_plan(plan, count, o.rate);
  }

  const Tremor tremor(o.tremor, tremor_random);
  const bool clip = is_arm(o.scenario);
  for (Eigen::Index k = 0; k < count; ++k) {
    Eigen::Vector3d p = demo.positions.row(k).transpose() + tremor(demo.t[k]);
    // The arm pushes against the device's stops; objects hold the tip inside by themselves.
    if (clip) p = clip_to_device(p);
    demo.positions.row(k) = p.transpose();
  }

  // Spikes: exactly round(outliers * count) samples, chosen without replacement (a partial
  // Fisher-Yates shuffle), displaced by outlier_min..outlier_max in a random direction.
  demo.outlier.assign(static_cast<std::size_t>(count), false);
  const auto spikes =
      static_cast<Eigen::Index>(std::round(o.outliers * static_cast<double>(count)));
  if (spikes > 0) {
    std::vector<Eigen::Index> index(static_cast<std::size_t>(count));
    std::iota(index.begin(), index.end(), 0);
    for (Eigen::Index i = 0; i < spikes; ++i) {
      const auto j = i + static_cast<Eigen::Index>(
                             outlier_random.below(static_cast<std::uint64_t>(count - i)));
      std::swap(index[static_cast<std::size_t>(i)], index[static_cast<std::size_t>(j)]);
      const Eigen::Index k = index[static_cast<std::size_t>(i)];
      demo.outlier[static_cast<std::size_t>(k)] = true;
      const double length = outlier_random.uniform(o.outlier_min, o.outlier_max);
      demo.positions.row(k) += (length * random_direction(outlier_random)).transpose();
    }
  }

  for (Eigen::Index k = 0; k < count; ++k) {
    for (int a = 0; a < 3; ++a) demo.positions(k, a) = quantise(demo.positions(k, a), o.resolution);
  }
  return demo;
}

}  // namespace workspan::demo
