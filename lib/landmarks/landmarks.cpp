// SPDX-License-Identifier: GPL-3.0-or-later
#include "landmarks/landmarks.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>
#include <optional>

#include "common/error.h"
#include "common/format.h"
#include "landmarks/ray_cast.h"
#include "mesh/exact/measures.h"
#include "tps/spline.h"
#include "tps/system.h"

namespace workspan {

std::string landmark_method_name(LandmarkMethod m) {
  switch (m) {
    case LandmarkMethod::PaperRays:
      return "paper-rays";
    case LandmarkMethod::Fibonacci:
      return "fibonacci";
    case LandmarkMethod::AngleMatched:
      return "angle-matched";
  }
  return "?";
}

LandmarkMethod parse_landmark_method(const std::string& name) {
  for (LandmarkMethod m :
       {LandmarkMethod::PaperRays, LandmarkMethod::Fibonacci, LandmarkMethod::AngleMatched}) {
    if (name == landmark_method_name(m)) return m;
  }
  throw InputError("unknown landmark method '" + name +
                   "'; use paper-rays, fibonacci or angle-matched");
}

std::string origin_method_name(OriginMethod m) {
  switch (m) {
    case OriginMethod::Median:
      return "median";
    case OriginMethod::VolumeCentroid:
      return "centroid";
    case OriginMethod::Deepest:
      return "deepest";
    case OriginMethod::InteriorGrid:
      return "interior-grid";
  }
  return "?";
}

double landmark_bending_energy(const Eigen::MatrixX3d& M, const Eigen::MatrixX3d& S) {
  return fit_tps(M, S).bending_energy();
}

// One boundary, normalised, with its caster and ray origin (normalised coordinates).
struct LandmarkBoundary::Impl {
  Normalisation normalisation;
  TriangleMesh mesh;  // normalised
  BoundaryRayCaster caster;
  InteriorOrigin origin;
  double inscribed_radius = 0.0;  // distance from the origin to the boundary, metres
};

namespace {

using PreparedBoundary = LandmarkBoundary::Impl;

/// `what` names the boundary ("master boundary") in the message of a centre or ray origin that
/// cannot be found.
PreparedBoundary prepare(const TriangleMesh& boundary, CentreMethod centre, const std::string& what,
                         const MeshQuery* query = nullptr) {
  try {
    const Normalisation n = normalisation(boundary, centre, query);
    TriangleMesh normalised{to_normalised(n, boundary.V), boundary.F};
    BoundaryRayCaster caster =
        query ? BoundaryRayCaster(*query, n.centre, n.scale) : BoundaryRayCaster(normalised);
    // The centre maps to the origin of the normalised frame (the start of every line L_j);
    // the deepest point is inside by construction, so it is never moved.
    const InteriorOrigin origin = interior_origin(caster, normalised.V, Eigen::Vector3d::Zero());
    // The clearance in metres: the normalisation scales the axes differently, so the
    // normalised distance does not map back; measure on the original boundary.
    const double radius =
        surface_distance(boundary, from_normalised(n, origin.point.transpose()).row(0).transpose());
    return PreparedBoundary{n, std::move(normalised), std::move(caster), origin, radius};
  } catch (const ComputeError& e) {
    throw ComputeError("the " + what + ": " + e.raw());  // which of the two boundaries
  }
}

void fill_boundary_report(const PreparedBoundary& b, BoundaryLandmarkReport& r) {
  r.normalisation = b.normalisation;
  r.origin = from_normalised(b.normalisation, b.origin.point.transpose()).row(0).transpose();
  r.origin_moved = b.origin.moved;
  r.inscribed_radius = b.inscribed_radius;
  switch (b.normalisation.method) {
    case CentreMethod::Median:
      r.origin_method = OriginMethod::Median;
      break;
    case CentreMethod::VolumeCentroid:
      r.origin_method = OriginMethod::VolumeCentroid;
      break;
    case CentreMethod::Deepest:
      r.origin_method = OriginMethod::Deepest;
      break;
  }
  if (b.origin.moved) r.origin_method = OriginMethod::InteriorGrid;
}

// Keep the first of every group of pairs whose master or slave landmarks coincide (within
// `tolerance`, normalised coordinates). Returns the kept rows.
std::vector<Eigen::Index> unique_pairs(const Eigen::MatrixX3d& M, const Eigen::MatrixX3d& S,
                                       const std::vector<Eigen::Index>& rows, double tolerance) {
  std::vector<Eigen::Index> kept;
  const double t2 = tolerance * tolerance;
  for (Eigen::Index r : rows) {
    bool coincident = false;
    for (Eigen::Index k : kept) {
      if ((M.row(r) - M.row(k)).squaredNorm() <= t2 || (S.row(r) - S.row(k)).squaredNorm() <= t2) {
        coincident = true;
        break;
      }
    }
    if (!coincident) kept.push_back(r);
  }
  return kept;
}

void require_enough_pairs(Eigen::Index pairs, const LandmarkOptions& o) {
  if (pairs < o.min_pairs) {
    // The parameter of the method that ran: d sets only the paper's rays, count the others'
    // (a command without d, such as map, has count).
    const std::string more = o.method == LandmarkMethod::PaperRays
                                 ? "cast more rays (" + param("landmarks.d") +
                                       ", or the fibonacci method with " +
                                       param("landmarks.count") + ")"
                             : o.method == LandmarkMethod::Fibonacci
                                 ? "cast more rays (" + param("landmarks.count") + ")"
                                 : "seed more directions (" + param("landmarks.count") + ")";
    throw ComputeError("only " + std::to_string(pairs) +
                       " landmark pairs remain, the spline needs " + std::to_string(o.min_pairs) +
                       "; " + more + " or check that the boundaries are solids");
  }
}

LandmarkPairs ray_landmarks(const PreparedBoundary& m, const PreparedBoundary& s,
                            const Eigen::MatrixX3d& D, const LandmarkOptions& o) {
  LandmarkPairs out;
  LandmarkReport& rep = out.report;
  rep.method = o.method;
  rep.rays = static_cast<int>(D.rows());
  rep.ray_set = ray_set_statistics(D, o.repeat_tolerance);
  const RayCast cm = cast_rays(m.caster, m.origin.point, D, kPaperRayLength);
  const RayCast cs = cast_rays(s.caster, s.origin.point, D, kPaperRayLength);
  fill_boundary_report(m, rep.master);
  fill_boundary_report(s, rep.slave);
  rep.master.misses = cm.misses;
  rep.slave.misses = cs.misses;
  std::vector<Eigen::Index> hit_both;
  for (Eigen::Index j = 0; j < D.rows(); ++j) {
    const auto sj = static_cast<std::size_t>(j);
    if (cm.crossings[sj] > 1) rep.master.multiple_crossings.push_back(static_cast<int>(j));
    if (cs.crossings[sj] > 1) rep.slave.multiple_crossings.push_back(static_cast<int>(j));
    if (cm.crossings[sj] > 0 && cs.crossings[sj] > 0) hit_both.push_back(j);
  }
  const std::vector<Eigen::Index> kept =
      unique_pairs(cm.points, cs.points, hit_both, o.merge_tolerance);
  rep.merged = static_cast<int>(hit_both.size() - kept.size());
  Eigen::MatrixX3d M(static_cast<Eigen::Index>(kept.size()), 3), S(M.rows(), 3);
  for (std::size_t i = 0; i < kept.size(); ++i) {
    M.row(static_cast<Eigen::Index>(i)) = cm.points.row(kept[i]);
    S.row(static_cast<Eigen::Index>(i)) = cs.points.row(kept[i]);
    out.source.push_back(static_cast<int>(kept[i]));
  }
  require_enough_pairs(M.rows(), o);
  out.master = from_normalised(m.normalisation, M);
  out.slave = from_normalised(s.normalisation, S);
  return out;
}

// Unit directions of the vertices from the origin; vertices at the origin get a zero row
// (they never match: their dot product with any direction is 0).
Eigen::MatrixX3d vertex_directions(const PreparedBoundary& b) {
  Eigen::MatrixX3d U = b.mesh.V.rowwise() - b.origin.point.transpose();
  for (Eigen::Index i = 0; i < U.rows(); ++i) {
    const double n = U.row(i).norm();
    U.row(i) = n > 0.0 ? (U.row(i) / n).eval() : Eigen::RowVector3d::Zero().eval();
  }
  return U;
}

// Indices of the `k` rows of U closest in direction to u (largest dot product), closest
// first, restricted to angle <= max_angle.
std::vector<Eigen::Index> nearest_directions(const Eigen::MatrixX3d& U, const Eigen::Vector3d& u,
                                             int k, double max_angle) {
  const Eigen::VectorXd dots = U * u;
  const double min_dot = std::cos(max_angle);
  std::vector<Eigen::Index> idx;
  for (Eigen::Index i = 0; i < U.rows(); ++i) {
    if (dots(i) >= min_dot) idx.push_back(i);
  }
  const auto take = std::min<std::size_t>(idx.size(), static_cast<std::size_t>(std::max(k, 0)));
  std::partial_sort(idx.begin(), idx.begin() + static_cast<std::ptrdiff_t>(take), idx.end(),
                    [&](Eigen::Index a, Eigen::Index b) { return dots(a) > dots(b); });
  idx.resize(take);
  return idx;
}

LandmarkPairs angle_matched_landmarks(const PreparedBoundary& m, const PreparedBoundary& s,
                                      const LandmarkOptions& o) {
  const AngleMatchOptions& a = o.angle;
  LandmarkPairs out;
  LandmarkReport& rep = out.report;
  rep.method = o.method;
  const Eigen::MatrixX3d seeds = fibonacci_directions(o.count);
  rep.rays = static_cast<int>(seeds.rows());
  fill_boundary_report(m, rep.master);
  fill_boundary_report(s, rep.slave);
  const Eigen::MatrixX3d Um = vertex_directions(m);
  const Eigen::MatrixX3d Us = vertex_directions(s);

  // Initial pairing: for each seed direction the master vertex closest in direction, and the
  // slave vertex closest to that vertex's direction; each vertex is used once.
  std::vector<Eigen::Index> pm, ps;  // paired vertex indices
  std::vector<bool> used_m(static_cast<std::size_t>(Um.rows()), false);
  std::vector<bool> used_s(static_cast<std::size_t>(Us.rows()), false);
  for (Eigen::Index j = 0; j < seeds.rows(); ++j) {
    const auto cand_m = nearest_directions(Um, seeds.row(j).transpose(), 1, a.max_angle);
    const auto cand_s = cand_m.empty()
                            ? std::vector<Eigen::Index>{}
                            : nearest_directions(Us, Um.row(cand_m[0]).transpose(), 1, a.max_angle);
    if (cand_m.empty() || cand_s.empty() || used_m[static_cast<std::size_t>(cand_m[0])] ||
        used_s[static_cast<std::size_t>(cand_s[0])]) {
      // No new vertex pair in this direction: a sparse boundary, or a seed whose closest
      // vertex another seed already took.
      if (cand_m.empty() || cand_s.empty()) {
        (cand_m.empty() ? rep.master : rep.slave).misses.push_back(static_cast<int>(j));
      } else {
        ++rep.merged;
      }
      continue;
    }
    used_m[static_cast<std::size_t>(cand_m[0])] = true;
    used_s[static_cast<std::size_t>(cand_s[0])] = true;
    pm.push_back(cand_m[0]);
    ps.push_back(cand_s[0]);
    out.source.push_back(static_cast<int>(j));
  }
  if (static_cast<int>(pm.size()) < o.min_pairs) {
    // Too few for the spline: say where the seeds went. A seed pairs only where both boundaries
    // have a vertex within max_angle of it, and the seeds of another count are other
    // directions, so at a few seeds the count is luck and need not grow with it.
    throw ComputeError(
        "only " + std::to_string(pm.size()) + " landmark pairs from " +
        std::to_string(seeds.rows()) + " seed directions, the spline needs " +
        std::to_string(o.min_pairs) + ": " + std::to_string(rep.master.misses.size()) +
        " found no master vertex within " + format_g(a.max_angle * 180.0 / std::numbers::pi) +
        " degrees, " + std::to_string(rep.slave.misses.size()) + " no slave vertex, " +
        std::to_string(rep.merged) + " a vertex already paired; another " +
        param("landmarks.count") +
        " seeds other directions, so few seeds give few pairs and more need not give more: "
        "seed many (" +
        param("landmarks.count") + " 100, as the presets do), or use fibonacci rays");
  }

  // The bending energy of landmark_bending_energy (the paper-kernel spline, as fit_tps fits
  // it) without an exception: TpsSystem::bending_energy is +inf for a candidate that cannot
  // be fitted, so it is never taken. The system L of eq. 6 depends on the master landmarks
  // alone, so one factorisation of the current master set serves every candidate that pairs
  // a master landmark with another slave vertex; a candidate that moves or drops a master
  // landmark has a system of its own, kept if it is accepted.
  const auto master_points = [&](const std::vector<Eigen::Index>& im) {
    Eigen::MatrixX3d M(static_cast<Eigen::Index>(im.size()), 3);
    for (std::size_t i = 0; i < im.size(); ++i)
      M.row(static_cast<Eigen::Index>(i)) = m.mesh.V.row(im[i]);
    return from_normalised(m.normalisation, M);
  };
  const auto slave_points = [&](const std::vector<Eigen::Index>& is) {
    Eigen::MatrixX3d S(static_cast<Eigen::Index>(is.size()), 3);
    for (std::size_t i = 0; i < is.size(); ++i)
      S.row(static_cast<Eigen::Index>(i)) = s.mesh.V.row(is[i]);
    return from_normalised(s.normalisation, S);
  };

  TpsSystem system(master_points(pm));  // of the current master landmarks pm
  double energy = system.bending_energy(slave_points(ps));
  if (!std::isfinite(energy)) {
    throw ComputeError(
        "the spline through the initial angle-matched pairs cannot be fitted; "
        "use paper-rays or fibonacci on these boundaries");
  }
  rep.energies.push_back(energy);
  const int max_drops = static_cast<int>(std::floor(a.max_drop_fraction * pm.size()));
  for (int sweep = 0; sweep < a.max_sweeps; ++sweep) {
    const double start = energy;
    bool changed = false;
    for (std::size_t i = 0; i < pm.size(); ++i) {
      // Alternatives for pair i: another slave vertex near the master vertex's direction, or
      // another master vertex near the slave vertex's direction; or dropping the pair.
      double best = energy;
      Eigen::Index best_m = pm[i], best_s = ps[i];
      std::optional<TpsSystem> best_system;  // when the best candidate moves master i
      const auto try_pair = [&](Eigen::Index cm, Eigen::Index cs) {
        if (used_m[static_cast<std::size_t>(cm)] && cm != pm[i]) return;
        if (used_s[static_cast<std::size_t>(cs)] && cs != ps[i]) return;
        if (cm == pm[i] && cs == ps[i]) return;
        auto ts = ps;
        ts[i] = cs;
        std::optional<TpsSystem> moved;
        if (cm != pm[i]) {
          auto tm = pm;
          tm[i] = cm;
          moved.emplace(master_points(tm));
        }
        const double e = (moved ? *moved : system).bending_energy(slave_points(ts));
        if (e < best) {
          best = e;
          best_m = cm;
          best_s = cs;
          best_system = std::move(moved);
        }
      };
      for (Eigen::Index cs :
           nearest_directions(Us, Um.row(pm[i]).transpose(), a.candidates + 1, a.max_angle)) {
        try_pair(pm[i], cs);
      }
      for (Eigen::Index cm :
           nearest_directions(Um, Us.row(ps[i]).transpose(), a.candidates + 1, a.max_angle)) {
        try_pair(cm, ps[i]);
      }
      double drop = std::numeric_limits<double>::infinity();
      std::optional<TpsSystem> drop_system;
      if (rep.dropped<max_drops&& static_cast<int>(pm.size())> o.min_pairs) {
        auto tm = pm;
        auto ts = ps;
        tm.erase(tm.begin() + static_cast<std::ptrdiff_t>(i));
        ts.erase(ts.begin() + static_cast<std::ptrdiff_t>(i));
        drop_system.emplace(master_points(tm));
        drop = drop_system->bending_energy(slave_points(ts));
      }
      if (drop < best && drop < (1.0 - a.drop_gain) * energy) {
        used_m[static_cast<std::size_t>(pm[i])] = false;
        used_s[static_cast<std::size_t>(ps[i])] = false;
        pm.erase(pm.begin() + static_cast<std::ptrdiff_t>(i));
        ps.erase(ps.begin() + static_cast<std::ptrdiff_t>(i));
        out.source.erase(out.source.begin() + static_cast<std::ptrdiff_t>(i));
        system = std::move(*drop_system);
        energy = drop;
        ++rep.dropped;
        changed = true;
        --i;  // the next pair moved into slot i (unsigned wrap-around is undone by ++i)
      } else if (best < energy) {
        used_m[static_cast<std::size_t>(pm[i])] = false;
        used_s[static_cast<std::size_t>(ps[i])] = false;
        used_m[static_cast<std::size_t>(best_m)] = true;
        used_s[static_cast<std::size_t>(best_s)] = true;
        pm[i] = best_m;
        ps[i] = best_s;
        if (best_system) system = std::move(*best_system);
        energy = best;
        ++rep.repaired;
        changed = true;
      }
    }
    rep.energies.push_back(energy);
    if (!changed || start - energy < a.tolerance * start) break;
  }

  Eigen::MatrixX3d M(static_cast<Eigen::Index>(pm.size()), 3), S(M.rows(), 3);
  Eigen::MatrixX3d directions(M.rows(), 3);
  for (std::size_t i = 0; i < pm.size(); ++i) {
    const auto r = static_cast<Eigen::Index>(i);
    M.row(r) = m.mesh.V.row(pm[i]);
    S.row(r) = s.mesh.V.row(ps[i]);
    directions.row(r) = Um.row(pm[i]);
  }
  rep.ray_set = ray_set_statistics(directions, o.repeat_tolerance);
  out.master = from_normalised(m.normalisation, M);
  out.slave = from_normalised(s.normalisation, S);
  return out;
}

}  // namespace

LandmarkBoundary::LandmarkBoundary(const TriangleMesh& boundary, CentreMethod centre,
                                   const std::string& what, const MeshQuery* query,
                                   const MeshCheck* check) {
  if (boundary.V.rows() == 0 || boundary.F.rows() == 0) {
    throw InputError("the " + what + " is empty; pass a closed triangle mesh");
  }
  // A workspace: one solid, no cavity.
  if (check) {
    require_single_solid(*check, what);
  } else {
    require_single_solid(boundary, what);
  }
  if (query && !(query->mesh().V.rows() == boundary.V.rows() &&
                 query->mesh().F.rows() == boundary.F.rows() && query->mesh().V == boundary.V &&
                 query->mesh().F == boundary.F)) {
    throw ComputeError("landmark boundary: the prepared query is of another mesh");
  }
  impl_ = std::make_unique<Impl>(prepare(boundary, centre, what, query));
}

LandmarkBoundary::~LandmarkBoundary() = default;
LandmarkBoundary::LandmarkBoundary(LandmarkBoundary&&) noexcept = default;
LandmarkBoundary& LandmarkBoundary::operator=(LandmarkBoundary&&) noexcept = default;

const LandmarkBoundary::Impl& LandmarkBoundary::impl() const {
  return *impl_;
}

CentreMethod LandmarkBoundary::centre() const {
  return impl_->normalisation.method;
}

BoundaryLandmarkReport LandmarkBoundary::report() const {
  BoundaryLandmarkReport r;
  fill_boundary_report(*impl_, r);
  return r;
}

namespace {

/// Options first, so that bad values fail before any geometry work: the directions of the
/// ray methods (none for AngleMatched).
Eigen::MatrixX3d checked_directions(const LandmarkOptions& o) {
  if (!(o.merge_tolerance >= 0.0) || !(o.repeat_tolerance >= 0.0)) {
    throw InputError("landmark tolerances must be >= 0");
  }
  if (o.method == LandmarkMethod::PaperRays) return paper_ray_directions(o.paper);
  const Eigen::MatrixX3d D = fibonacci_directions(o.count);
  return o.method == LandmarkMethod::Fibonacci ? D : Eigen::MatrixX3d();
}

LandmarkPairs prepared_landmarks(const PreparedBoundary& m, const PreparedBoundary& s,
                                 const Eigen::MatrixX3d& D, const LandmarkOptions& o) {
  switch (o.method) {
    case LandmarkMethod::PaperRays:
    case LandmarkMethod::Fibonacci:
      return ray_landmarks(m, s, D, o);
    case LandmarkMethod::AngleMatched:
      return angle_matched_landmarks(m, s, o);
  }
  throw InputError("unknown landmark method");
}

}  // namespace

void check_landmark_options(const LandmarkOptions& options) {
  (void)checked_directions(options);
}

LandmarkPairs compute_landmarks(const TriangleMesh& master, const TriangleMesh& slave,
                                const LandmarkOptions& o) {
  if (master.V.rows() == 0 || master.F.rows() == 0) {
    throw InputError("the master boundary is empty; pass a closed triangle mesh");
  }
  if (slave.V.rows() == 0 || slave.F.rows() == 0) {
    throw InputError("the slave boundary is empty; pass a closed triangle mesh");
  }
  const Eigen::MatrixX3d D = checked_directions(o);
  require_single_solid(master, "master boundary");
  require_single_solid(slave, "slave boundary");
  const PreparedBoundary m = prepare(master, o.centre, "master boundary");
  const PreparedBoundary s = prepare(slave, o.centre, "slave boundary");
  return prepared_landmarks(m, s, D, o);
}

LandmarkPairs compute_landmarks(const LandmarkBoundary& master, const LandmarkBoundary& slave,
                                const LandmarkOptions& o) {
  const Eigen::MatrixX3d D = checked_directions(o);
  for (const LandmarkBoundary* b : {&master, &slave}) {
    if (b->centre() != o.centre) {
      throw InputError("the " + std::string(b == &master ? "master" : "slave") +
                       " boundary was prepared about its " + centre_method_name(b->centre()) +
                       ", the landmarks ask for the " + centre_method_name(o.centre) +
                       "; prepare it with the landmarks' centre");
    }
  }
  return prepared_landmarks(master.impl(), slave.impl(), D, o);
}

namespace {

BoundaryStarCheck star_check(const PreparedBoundary& b, const Eigen::MatrixX3d& D) {
  BoundaryStarCheck out;
  fill_boundary_report(b, out.origin);
  out.rays = check_star_shaped(b.caster, b.origin.point, D, kPaperRayLength);
  return out;
}

}  // namespace

BoundaryStarCheck check_star_shaped(const TriangleMesh& boundary, CentreMethod centre,
                                    int directions) {
  if (boundary.V.rows() == 0 || boundary.F.rows() == 0) {
    throw InputError("the boundary is empty; pass a closed triangle mesh");
  }
  const Eigen::MatrixX3d D = fibonacci_directions(directions);  // options before geometry
  require_closed(boundary, "boundary");
  return star_check(prepare(boundary, centre, "boundary"), D);
}

BoundaryStarCheck check_star_shaped(const LandmarkBoundary& boundary, int directions) {
  return star_check(boundary.impl(), fibonacci_directions(directions));
}

void landmark_ray_lines(const LandmarkPairs& pairs, Eigen::MatrixX3d& V, Eigen::MatrixX2i& E) {
  const Eigen::Index n = pairs.master.rows();
  V.resize(2 * n + 2, 3);
  E.resize(2 * n, 2);
  V.row(0) = pairs.report.master.origin.transpose();
  V.row(1) = pairs.report.slave.origin.transpose();
  V.middleRows(2, n) = pairs.master;
  V.bottomRows(n) = pairs.slave;
  for (Eigen::Index i = 0; i < n; ++i) {
    E.row(i) << 0, static_cast<int>(2 + i);
    E.row(n + i) << 1, static_cast<int>(2 + n + i);
  }
}

}  // namespace workspan
