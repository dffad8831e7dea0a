// SPDX-License-Identifier: GPL-3.0-or-later
#include "mapping/mapping.h"

#include "common/error.h"
#include "common/parallel.h"

namespace workspan {
namespace {

// Rough cost of one value + Jacobian, in elementary operations, for parallel_for_rows.
double point_cost(const Mapping& g) {
  switch (g.model()) {
    case MapModel::Tps:
      return 40.0 * double(g.tps()->centre_count() + 4);
    case MapModel::Radial:
      return 30.0 * double(g.radial()->parts().directions.rows() + 4);
    case MapModel::Flow: {
      double c = 0.0;
      for (const ThinPlateSpline& s : g.flow()->steps()) c += 40.0 * double(s.centre_count() + 4);
      return c;
    }
  }
  return 1.0;
}

}  // namespace

const char* map_model_name(MapModel model) {
  switch (model) {
    case MapModel::Tps:
      return "tps";
    case MapModel::Radial:
      return "radial";
    case MapModel::Flow:
      return "flow";
  }
  return "unknown";
}

MapModel parse_map_model(const std::string& name) {
  if (name == "tps") return MapModel::Tps;
  if (name == "radial") return MapModel::Radial;
  if (name == "flow") return MapModel::Flow;
  throw InputError("unknown mapping model '" + name + "'; use tps, radial or flow");
}

Mapping::Mapping(ThinPlateSpline tps) : m_(std::move(tps)) {
  init_frame();
}
Mapping::Mapping(RadialMap radial) : m_(std::move(radial)) {
  init_frame();
}
Mapping::Mapping(FlowMap flow) : m_(std::move(flow)) {
  init_frame();
}

void Mapping::init_frame() {
  if (const ThinPlateSpline* t = tps()) {  // the spline's own normalisation is exactly this
    master_centre_ = t->parts().centre;
    master_scale_ = t->parts().scale;
    return;
  }
  const Eigen::MatrixX3d& S = source();
  if (S.rows() == 0) return;
  master_centre_ = S.colwise().mean().transpose();
  const double r = (S.rowwise() - master_centre_.transpose()).rowwise().norm().maxCoeff();
  if (r > 0.0) master_scale_ = r;
}

MapModel Mapping::model() const {
  return static_cast<MapModel>(m_.index());
}

Eigen::Vector3d Mapping::operator()(const Eigen::Vector3d& x) const {
  return std::visit([&](const auto& g) -> Eigen::Vector3d { return g(x); }, m_);
}

Eigen::Matrix3d Mapping::jacobian(const Eigen::Vector3d& x) const {
  return std::visit([&](const auto& g) -> Eigen::Matrix3d { return g.jacobian(x); }, m_);
}

void Mapping::evaluate(const Eigen::Vector3d& x, Eigen::Vector3d& y, Eigen::Matrix3d& J) const {
  if (const ThinPlateSpline* t = tps()) {
    y = (*t)(x);
    J = t->jacobian(x);
  } else if (const RadialMap* r = radial()) {
    r->evaluate(x, y, J);
  } else {
    flow()->evaluate(x, y, J);
  }
}

Eigen::MatrixX3d Mapping::evaluate(const Eigen::MatrixX3d& X) const {
  if (const ThinPlateSpline* t = tps()) return t->evaluate(X);  // its own blocked loops
  Eigen::MatrixX3d out(X.rows(), 3);
  parallel_for_rows(X.rows(), double(X.rows()) * point_cost(*this),
                    [&](Eigen::Index begin, Eigen::Index end) {
                      for (Eigen::Index i = begin; i < end; ++i)
                        out.row(i) = (*this)(X.row(i).transpose()).transpose();
                    });
  return out;
}

Eigen::MatrixXd Mapping::evaluate_jacobians(const Eigen::MatrixX3d& X) const {
  if (const ThinPlateSpline* t = tps()) return t->evaluate_jacobians(X);
  Eigen::MatrixX3d Y;  // the values come with the Jacobians for the other models
  Eigen::MatrixXd out;
  evaluate(X, Y, out);
  return out;
}

void Mapping::evaluate(const Eigen::MatrixX3d& X, Eigen::MatrixX3d& Y, Eigen::MatrixXd& JX) const {
  if (tps()) {  // the spline's own blocked loops, one for values and one for Jacobians
    Y = evaluate(X);
    JX = evaluate_jacobians(X);
    return;
  }
  Y.resize(X.rows(), 3);
  JX.resize(X.rows(), 9);
  parallel_for_rows(X.rows(), double(X.rows()) * point_cost(*this),
                    [&](Eigen::Index begin, Eigen::Index end) {
                      Eigen::Vector3d y;
                      Eigen::Matrix3d J;
                      for (Eigen::Index i = begin; i < end; ++i) {
                        evaluate(Eigen::Vector3d(X.row(i).transpose()), y, J);
                        Y.row(i) = y.transpose();
                        for (int a = 0; a < 3; ++a)
                          for (int b = 0; b < 3; ++b) JX(i, 3 * a + b) = J(a, b);
                      }
                    });
}

namespace {

// Each model's landmark pairs.
const Eigen::MatrixX3d& sources(const ThinPlateSpline& g) {
  return g.parts().source;
}
const Eigen::MatrixX3d& sources(const RadialMap& g) {
  return g.parts().source;
}
const Eigen::MatrixX3d& sources(const FlowMap& g) {
  return g.source();
}
const Eigen::MatrixX3d& targets(const ThinPlateSpline& g) {
  return g.parts().target;
}
const Eigen::MatrixX3d& targets(const RadialMap& g) {
  return g.parts().target;
}
const Eigen::MatrixX3d& targets(const FlowMap& g) {
  return g.target();
}

}  // namespace

const Eigen::MatrixX3d& Mapping::source() const {
  return std::visit([](const auto& g) -> const Eigen::MatrixX3d& { return sources(g); }, m_);
}

const Eigen::MatrixX3d& Mapping::target() const {
  return std::visit([](const auto& g) -> const Eigen::MatrixX3d& { return targets(g); }, m_);
}

Eigen::MatrixX3d Mapping::landmark_residuals() const {
  return evaluate(source()) - target();
}

}  // namespace workspan
