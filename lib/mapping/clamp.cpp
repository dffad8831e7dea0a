// SPDX-License-Identifier: GPL-3.0-or-later
#include "mapping/clamp.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include "common/error.h"
#include "mesh/check.h"

namespace workspan {

namespace {

constexpr int kLeafSize = 4;
constexpr int kMaxDepth = 60;  // the traversal stack below holds 2 entries per level

double box_distance2(const Eigen::Vector3d& p, const Eigen::Vector3d& lo,
                     const Eigen::Vector3d& hi) {
  const Eigen::Vector3d d = (lo - p).cwiseMax(p - hi).cwiseMax(0.0);
  return d.squaredNorm();
}

double corner_angle(const Eigen::Vector3d& at, const Eigen::Vector3d& u, const Eigen::Vector3d& v) {
  const Eigen::Vector3d a = u - at, b = v - at;
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

}  // namespace

BoundaryClamp::BoundaryClamp(const TriangleMesh& boundary) : mesh_(boundary) {
  const Eigen::Index nf = mesh_.F.rows(), nv = mesh_.V.rows();
  if (nf == 0 || nv == 0) {
    throw InputError("the slave boundary mesh is empty; give a closed triangle mesh");
  }
  if (!mesh_.V.allFinite()) throw InputError("the slave boundary mesh has NaN or Inf vertices");
  if (mesh_.F.minCoeff() < 0 || mesh_.F.maxCoeff() >= nv) {
    throw InputError("the slave boundary mesh has a face index outside its vertex list");
  }
  face_normal_.resize(nf);
  centroid_.resize(nf);
  vertex_normal_.assign(nv, Eigen::Vector3d::Zero());
  edge_normal_.assign(3 * nf, Eigen::Vector3d::Zero());
  for (Eigen::Index f = 0; f < nf; ++f) {
    const Eigen::Vector3d a = mesh_.V.row(mesh_.F(f, 0)), b = mesh_.V.row(mesh_.F(f, 1)),
                          c = mesh_.V.row(mesh_.F(f, 2));
    const Eigen::Vector3d n = (b - a).cross(c - a);
    face_normal_[f] = n.norm() > 0 ? Eigen::Vector3d(n.normalized()) : Eigen::Vector3d::Zero();
    centroid_[f] = (a + b + c) / 3.0;
    const std::array<Eigen::Vector3d, 3> p = {a, b, c};
    for (int k = 0; k < 3; ++k) {
      vertex_normal_[mesh_.F(f, k)] +=
          corner_angle(p[k], p[(k + 1) % 3], p[(k + 2) % 3]) * face_normal_[f];
    }
  }
  // Edges in the order the faces first name them (mesh/check.h), so that the edge an error
  // names does not depend on a hash order.
  for (const EdgeFaces& e : edge_faces(mesh_.F)) {
    if (e.count != 2) {
      const int fe = e.first, f = fe / 3, k = fe % 3;
      const int i = mesh_.F(f, k), j = mesh_.F(f, (k + 1) % 3);
      throw InputError("the slave boundary mesh is not closed and manifold: edge (" +
                       std::to_string(std::min(i, j)) + ", " + std::to_string(std::max(i, j)) +
                       ") has " + std::to_string(e.count) +
                       " face(s) instead of 2; use a closed boundary mesh");
    }
    const Eigen::Vector3d n = face_normal_[e.first / 3] + face_normal_[e.second / 3];
    edge_normal_[e.first] = n;
    edge_normal_[e.second] = n;
  }
  order_.resize(nf);
  std::iota(order_.begin(), order_.end(), 0);
  nodes_.reserve(static_cast<std::size_t>(2 * nf / kLeafSize + 2));
  build(0, static_cast<int>(nf), 0);
}

int BoundaryClamp::build(int first, int count, int depth) {
  const int index = static_cast<int>(nodes_.size());
  nodes_.push_back({});
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo, clo = lo, chi = hi;
  for (int i = first; i < first + count; ++i) {
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d v = mesh_.V.row(mesh_.F(order_[i], k));
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v);
    }
    clo = clo.cwiseMin(centroid_[order_[i]]);
    chi = chi.cwiseMax(centroid_[order_[i]]);
  }
  if (count <= kLeafSize || depth >= kMaxDepth) {
    nodes_[index] = {lo, hi, first, count, -1, -1};
    return index;
  }
  int axis = 0;
  (chi - clo).maxCoeff(&axis);
  const int half = count / 2;
  std::nth_element(order_.begin() + first, order_.begin() + first + half,
                   order_.begin() + first + count,
                   [&](int a, int b) { return centroid_[a][axis] < centroid_[b][axis]; });
  const int left = build(first, half, depth + 1);
  const int right = build(first + half, count - half, depth + 1);
  nodes_[index] = {lo, hi, first, 0, left, right};
  return index;
}

void BoundaryClamp::closest_in_face(int f, const Eigen::Vector3d& p, double& best_d2,
                                    Eigen::Vector3d& best_point,
                                    Eigen::Vector3d& best_normal) const {
  // Closest point on a triangle with the feature it lies on (Ericson, Real-Time Collision
  // Detection, 5.1.5); the feature picks the pseudo-normal.
  const Eigen::Vector3d a = mesh_.V.row(mesh_.F(f, 0)), b = mesh_.V.row(mesh_.F(f, 1)),
                        c = mesh_.V.row(mesh_.F(f, 2));
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  Eigen::Vector3d q;
  const Eigen::Vector3d* n = nullptr;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  const double vc = d1 * d4 - d3 * d2, vb = d5 * d2 - d1 * d6, va = d3 * d6 - d5 * d4;
  if (d1 <= 0 && d2 <= 0) {
    q = a;
    n = &vertex_normal_[mesh_.F(f, 0)];
  } else if (d3 >= 0 && d4 <= d3) {
    q = b;
    n = &vertex_normal_[mesh_.F(f, 1)];
  } else if (d6 >= 0 && d5 <= d6) {
    q = c;
    n = &vertex_normal_[mesh_.F(f, 2)];
  } else if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    q = a + (d1 / (d1 - d3)) * ab;
    n = &edge_normal_[3 * f + 0];
  } else if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    q = b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
    n = &edge_normal_[3 * f + 1];
  } else if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    q = a + (d2 / (d2 - d6)) * ac;
    n = &edge_normal_[3 * f + 2];
  } else {
    const double denom = 1.0 / (va + vb + vc);
    q = a + ab * (vb * denom) + ac * (vc * denom);
    n = &face_normal_[f];
  }
  const double d2q = (p - q).squaredNorm();
  if (d2q < best_d2) {
    best_d2 = d2q;
    best_point = q;
    best_normal = *n;
  }
}

double BoundaryClamp::signed_distance(const Eigen::Vector3d& p, Eigen::Vector3d* closest) const {
  double best_d2 = std::numeric_limits<double>::infinity();
  Eigen::Vector3d best_point = Eigen::Vector3d::Zero(), best_normal = Eigen::Vector3d::Zero();
  std::array<int, 2 * kMaxDepth + 4> stack;
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    if (box_distance2(p, node.lo, node.hi) >= best_d2) continue;
    if (node.count > 0) {
      for (int i = node.first; i < node.first + node.count; ++i) {
        closest_in_face(order_[i], p, best_d2, best_point, best_normal);
      }
      continue;
    }
    // Visit the nearer child first: push it last.
    const double dl = box_distance2(p, nodes_[node.left].lo, nodes_[node.left].hi);
    const double dr = box_distance2(p, nodes_[node.right].lo, nodes_[node.right].hi);
    if (dl < dr) {
      stack[top++] = node.right;
      stack[top++] = node.left;
    } else {
      stack[top++] = node.left;
      stack[top++] = node.right;
    }
  }
  if (closest != nullptr) *closest = best_point;
  const double d = std::sqrt(best_d2);
  return (p - best_point).dot(best_normal) > 0.0 ? d : -d;
}

Eigen::Vector3d BoundaryClamp::clamp(const Eigen::Vector3d& p) const {
  Eigen::Vector3d q;
  return signed_distance(p, &q) > 0.0 ? q : p;
}

Eigen::MatrixX3d BoundaryClamp::clamp(const Eigen::MatrixX3d& P, Eigen::Index* moved) const {
  Eigen::MatrixX3d out(P.rows(), 3);
  Eigen::Index count = 0;
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    Eigen::Vector3d q;
    const Eigen::Vector3d p = P.row(i);
    if (signed_distance(p, &q) > 0.0) {
      out.row(i) = q;
      ++count;
    } else {
      out.row(i) = p;
    }
  }
  if (moved != nullptr) *moved = count;
  return out;
}

}  // namespace workspan
