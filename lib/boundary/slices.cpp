// SPDX-License-Identifier: GPL-3.0-or-later
// The paper's boundary (section III-A): the 3D hull approximated by 2D convex hulls of
// cross-sections. Measured samples never share a coordinate exactly, so a cross-section is
// a band of thickness H; the paper leaves H and the joining of the polygons open. Here:
//   - H from the data: about `samples_per_band` samples a band, 2 to `max_bands` bands, or one
//     band over the whole extent when those leave a single polygon of samples at one height
//     (its stack would be flat);
//   - each band's samples projected onto the slicing plane, CGAL's 2D convex hull
//     (Akl-Toussaint + Graham-Andrew, the quickhull-like scheme of the paper's Figure 3);
//   - each polygon placed at its band's centre, the first and last at the extreme heights
//     of their samples so the stack spans the data;
//   - consecutive polygons stitched by angle around their own centroids (every hull
//     vertex kept, no resampling): a strip of n + m triangles between an n-gon and an
//     m-gon, and the two end polygons capped by fans (convex, so fans are valid).
// The result is a topological sphere, hence closed and manifold by construction.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/convex_hull_2.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "boundary/boundary.h"
#include "common/error.h"
#include "common/format.h"
#include "mesh/exact/measures.h"

namespace workspan {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point2 = Kernel::Point_2;

/// One stacked polygon: its height along the axis and its vertices, counter-clockwise in
/// the (u, v) plane, starting at the smallest polar angle around the centroid.
struct Ring {
  double height = 0.0;
  std::vector<Point2> vertices;
  std::vector<double> angle;  ///< increasing, in [angle[0], angle[0] + 2 pi)
};

Ring make_ring(std::vector<Point2> hull, double height) {
  double cu = 0.0, cv = 0.0;
  for (const Point2& p : hull) cu += p.x(), cv += p.y();
  cu /= static_cast<double>(hull.size());
  cv /= static_cast<double>(hull.size());
  const auto polar = [&](const Point2& p) {
    double a = std::atan2(p.y() - cv, p.x() - cu);
    return a < 0.0 ? a + 2.0 * std::numbers::pi : a;
  };
  std::size_t first = 0;
  for (std::size_t i = 1; i < hull.size(); ++i) {
    if (polar(hull[i]) < polar(hull[first])) first = i;
  }
  std::rotate(hull.begin(), hull.begin() + static_cast<std::ptrdiff_t>(first), hull.end());
  Ring r;
  r.height = height;
  r.vertices = std::move(hull);
  double previous = -1.0;
  for (const Point2& p : r.vertices) {
    double a = polar(p);
    while (a < previous) a += 2.0 * std::numbers::pi;  // counter-clockwise: angles increase
    r.angle.push_back(a);
    previous = a;
  }
  return r;
}

/// The samples cut into `bands` bands of thickness H from `lo` along column `h_col` (u and v
/// the next two columns, cyclically): the polygon of each band that holds 3 non-collinear
/// samples, and the others as skipped.
struct Bands {
  std::vector<Ring> rings;
  std::vector<int> ring_band;              ///< the band of each ring
  std::vector<double> band_min, band_max;  ///< the extreme heights of each band's samples
  std::vector<SkippedBand> skipped;
};

Bands cut_bands(const Eigen::MatrixX3d& P, int h_col, double lo, double hi, int bands, double H) {
  const int u_col = (h_col + 1) % 3, v_col = (h_col + 2) % 3;
  Bands out;
  std::vector<std::vector<Point2>> band_points(static_cast<std::size_t>(bands));
  out.band_min.assign(static_cast<std::size_t>(bands), hi);
  out.band_max.assign(static_cast<std::size_t>(bands), lo);
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    const double h = P(i, h_col);
    const auto b = static_cast<std::size_t>(std::min(bands - 1, static_cast<int>((h - lo) / H)));
    band_points[b].emplace_back(P(i, u_col), P(i, v_col));
    out.band_min[b] = std::min(out.band_min[b], h);
    out.band_max[b] = std::max(out.band_max[b], h);
  }
  for (int b = 0; b < bands; ++b) {
    const auto& pts = band_points[static_cast<std::size_t>(b)];
    SkippedBand skip{b, lo + b * H, std::min(hi, lo + (b + 1) * H), static_cast<int>(pts.size()),
                     ""};
    if (pts.size() < 3) {
      skip.reason = "fewer than 3 samples";
      out.skipped.push_back(skip);
      continue;
    }
    std::vector<Point2> hull;
    CGAL::convex_hull_2(pts.begin(), pts.end(), std::back_inserter(hull));
    if (hull.size() < 3) {
      skip.reason = "collinear samples";
      out.skipped.push_back(skip);
      continue;
    }
    out.rings.push_back(make_ring(std::move(hull), lo + (b + 0.5) * H));
    out.ring_band.push_back(b);
  }
  return out;
}

}  // namespace

void slices_boundary(const Eigen::MatrixX3d& P, const BoundaryOptions& options, Boundary& out) {
  // (u, v, h) is a cyclic permutation of (x, y, z), so it keeps orientation.
  const int h_col = options.axis == SliceAxis::Z ? 2 : 0;
  const int u_col = (h_col + 1) % 3, v_col = (h_col + 2) % 3;
  const double lo = P.col(h_col).minCoeff(), hi = P.col(h_col).maxCoeff();
  const double extent = hi - lo;
  if (!(extent > 0.0)) {
    throw InputError(
        "all samples have the same height along the slicing axis; slice along "
        "the other axis (" +
        param("boundary.axis") + ")");
  }
  int bands = 0;
  double H = options.slice_thickness;
  if (H > 0.0) {
    const double count = std::ceil(extent / H);
    if (count > 100000.0) {
      throw InputError("slice thickness " + format_g(H) + " m cuts the " + format_g(extent) +
                       " m extent into more than 100000 bands; use a "
                       "larger " +
                       param("boundary.slice_thickness"));
    }
    bands = std::max(1, static_cast<int>(count));
  } else if (H < 0.0 || std::isnan(H)) {
    throw InputError("slice thickness must be positive (metres), got " + format_g(H));
  } else {
    const auto per_band = static_cast<Eigen::Index>(std::max(options.samples_per_band, 3));
    bands = static_cast<int>(
        std::clamp<Eigen::Index>(P.rows() / per_band, 2, std::max(options.max_bands, 2)));
    H = extent / bands;
  }

  Bands cut = cut_bands(P, h_col, lo, hi, bands, H);
  // One polygon whose samples share one height (every other band too thin to outline: the
  // apex of a pyramid alone in the band above its base) would stack into a flat prism, no
  // volume, which the boundary check calls inward-oriented. The data's own thickness gives way
  // to one band over the whole extent, the prism of every sample; a thickness given is kept,
  // and refused.
  if (cut.rings.size() == 1) {
    const auto only = static_cast<std::size_t>(cut.ring_band.front());
    if (!(cut.band_max[only] > cut.band_min[only])) {
      if (options.slice_thickness > 0.0) {
        throw ComputeError(
            "slice thickness " + format_g(H) + " m leaves one band that holds 3 non-collinear " +
            "samples, and they all lie at the height " + format_g(cut.band_min[only]) +
            " m: the boundary would be flat; use a larger " + param("boundary.slice_thickness") +
            " (" + format_g(extent) + " m puts every sample in one band) or another " +
            param("boundary.method"));
      }
      bands = 1;
      H = extent;
      cut = cut_bands(P, h_col, lo, hi, bands, H);
    }
  }
  out.skipped = std::move(cut.skipped);
  std::vector<Ring>& rings = cut.rings;
  if (rings.empty()) {
    throw ComputeError("no band of thickness " + std::to_string(H) +
                       " m holds 3 non-collinear samples; use a larger " +
                       param("boundary.slice_thickness"));
  }
  // The stack spans its samples: the end polygons move to the extreme heights of their
  // bands' samples.
  const auto first_band = static_cast<std::size_t>(cut.ring_band.front());
  const auto last_band = static_cast<std::size_t>(cut.ring_band.back());
  rings.front().height = cut.band_min[first_band];
  if (rings.size() == 1) rings.push_back(rings.front());  // one band: a prism
  rings.back().height = cut.band_max[last_band];

  std::vector<int> offset(rings.size());
  int nv = 0;
  for (std::size_t r = 0; r < rings.size(); ++r) {
    offset[r] = nv;
    nv += static_cast<int>(rings[r].vertices.size());
  }
  TriangleMesh& m = out.mesh;
  m.V.resize(nv, 3);
  for (std::size_t r = 0; r < rings.size(); ++r) {
    for (std::size_t k = 0; k < rings[r].vertices.size(); ++k) {
      auto row = m.V.row(offset[r] + static_cast<int>(k));
      row(u_col) = rings[r].vertices[k].x();
      row(v_col) = rings[r].vertices[k].y();
      row(h_col) = rings[r].height;
    }
  }
  std::vector<Eigen::RowVector3i> faces;
  // Bottom cap faces down the axis, top cap up (counter-clockwise rings seen from above).
  const Ring& bottom = rings.front();
  for (int k = 1; k + 1 < static_cast<int>(bottom.vertices.size()); ++k) {
    faces.emplace_back(offset.front(), offset.front() + k + 1, offset.front() + k);
  }
  const Ring& top = rings.back();
  for (int k = 1; k + 1 < static_cast<int>(top.vertices.size()); ++k) {
    faces.emplace_back(offset.back(), offset.back() + k, offset.back() + k + 1);
  }
  for (std::size_t r = 0; r + 1 < rings.size(); ++r) {
    const Ring& A = rings[r];
    const Ring& B = rings[r + 1];
    const int n = static_cast<int>(A.vertices.size()), mm = static_cast<int>(B.vertices.size());
    const auto a_angle = [&](int i) {
      return i < n ? A.angle[i] : A.angle[0] + 2.0 * std::numbers::pi;
    };
    const auto b_angle = [&](int j) {
      return j < mm ? B.angle[j] : B.angle[0] + 2.0 * std::numbers::pi;
    };
    const auto a = [&](int i) { return offset[r] + i % n; };
    const auto b = [&](int j) { return offset[r + 1] + j % mm; };
    // Merge the two angle sequences: advance on the ring whose next vertex comes first.
    int i = 0, j = 0;
    while (i < n || j < mm) {
      if (j == mm || (i < n && a_angle(i + 1) <= b_angle(j + 1))) {
        faces.emplace_back(a(i), a(i + 1), b(j));
        ++i;
      } else {
        faces.emplace_back(a(i), b(j + 1), b(j));
        ++j;
      }
    }
  }
  m.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (std::size_t f = 0; f < faces.size(); ++f) m.F.row(static_cast<Eigen::Index>(f)) = faces[f];
  if (volume(m) < 0.0) m.F.col(1).swap(m.F.col(2));

  out.axis = options.axis;
  out.slice_thickness = H;
  out.bands = bands;
}

}  // namespace workspan
