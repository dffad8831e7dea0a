// SPDX-License-Identifier: GPL-3.0-or-later
// The mapping g: master workspace -> slave workspace, whatever model it was fitted with.
//
// Three models (docs/mapping.md, "Mapping models"):
//  - Tps: the paper's thin plate spline through the landmark pairs (tps/spline.h). Exact at the
//    landmarks, smooth, but nothing keeps it injective: it folds (det dg/dx <= 0) between them.
//  - Radial: a star-shaped map about the two boundaries' ray origins (mapping/radial.h),
//    g = o_s + a_s .* R(r, u) u in normalised frames; det dg/dx > 0 everywhere by construction.
//  - Flow: the spline composed of K small steps along straight landmark paths
//    (mapping/flow.h), K chosen so every step is a perturbation of the identity on the
//    master workspace: for boundaries that are not star-shaped.
// A Mapping evaluates one point (value and Jacobian) without heap allocation, for a 1 kHz loop,
// and batches on all cores.
#pragma once

#include <Eigen/Core>
#include <string>
#include <variant>

#include "mapping/flow.h"
#include "mapping/radial.h"
#include "tps/spline.h"

namespace workspan {

enum class MapModel { Tps, Radial, Flow };

/// "tps", "radial" or "flow".
const char* map_model_name(MapModel model);
/// Inverse of map_model_name; throws InputError naming the value and the choices.
MapModel parse_map_model(const std::string& name);

class Mapping {
 public:
  Mapping() = default;
  Mapping(ThinPlateSpline tps);  // NOLINT: implicit, a spline is a mapping
  Mapping(RadialMap radial);     // NOLINT
  Mapping(FlowMap flow);         // NOLINT

  MapModel model() const;

  /// g(x), metres. Allocates nothing.
  Eigen::Vector3d operator()(const Eigen::Vector3d& x) const;
  /// dg/dx at x (row i: gradient of output i). Allocates nothing.
  Eigen::Matrix3d jacobian(const Eigen::Vector3d& x) const;
  /// Both at once (cheaper than two calls for every model). Allocates nothing.
  void evaluate(const Eigen::Vector3d& x, Eigen::Vector3d& y, Eigen::Matrix3d& J) const;

  /// g at every row: #X by 3 -> #X by 3, on all cores for large batches.
  Eigen::MatrixX3d evaluate(const Eigen::MatrixX3d& X) const;
  /// dg/dx at every row: #X by 9, row-major j11, j12, j13, j21, ..., j33.
  Eigen::MatrixXd evaluate_jacobians(const Eigen::MatrixX3d& X) const;
  /// Both at every row, the same values as the two calls above (one pass for the models that
  /// compute g and dg/dx together): Y #X by 3, JX #X by 9.
  void evaluate(const Eigen::MatrixX3d& X, Eigen::MatrixX3d& Y, Eigen::MatrixXd& JX) const;

  /// The landmark pairs the mapping was fitted to (#n by 3 each, metres; may be empty).
  const Eigen::MatrixX3d& source() const;
  const Eigen::MatrixX3d& target() const;
  /// g(source_i) - target_i, #n by 3 (metres).
  Eigen::MatrixX3d landmark_residuals() const;

  /// A length (metres) of the master workspace: the radius of the master landmarks' cloud
  /// (largest distance from their mean), or 1 when there are none. The inverse caps its
  /// steps with it.
  double master_scale() const { return master_scale_; }
  /// The mean of the master landmarks (metres), or the origin when there are none. For a TPS
  /// both are its normalisation (SplineParts::centre, scale).
  const Eigen::Vector3d& master_centre() const { return master_centre_; }

  /// The model, when it is of that kind (else nullptr).
  const ThinPlateSpline* tps() const { return std::get_if<ThinPlateSpline>(&m_); }
  const RadialMap* radial() const { return std::get_if<RadialMap>(&m_); }
  const FlowMap* flow() const { return std::get_if<FlowMap>(&m_); }

 private:
  void init_frame();
  std::variant<ThinPlateSpline, RadialMap, FlowMap> m_;
  Eigen::Vector3d master_centre_ = Eigen::Vector3d::Zero();
  double master_scale_ = 1.0;
};

}  // namespace workspan
