// SPDX-License-Identifier: GPL-3.0-or-later
// The prepared queries on one triangle mesh: inside, signed distance, closest point and the
// crossings of a segment, on one bounding-volume hierarchy built once (Eigen only, in the
// core library).
//
// Built once per mesh and passed down: the clamp onto the slave boundary (mapping/clamp.h
// wraps it), the map's check (pipeline/quality.h) and the landmark rays
// (landmarks/ray_cast.h) query it; the rays and the deepest point, which work in a boundary's
// normalised frame, take it mapped there (in_frame) on the same hierarchy. Point queries walk the
// hierarchy and allocate nothing, so a controller can call them in its 1 kHz loop.
//
// Inside/outside comes from the sign of the distance along the angle-weighted pseudo-normal
// of the closest feature (Baerentzen and Aanaes, 2005), exact for closed, manifold,
// outward-oriented meshes up to rounding at the surface.
//
// Segment crossings are decided with orientation predicates evaluated in double precision
// with a forward error bound (Shewchuk's orient3d bound): a sign the bound cannot certify (a
// segment through an edge or a vertex, in a face's plane, or a degenerate face) is not
// guessed, the query reports itself undecided and the caller decides it exactly (the
// landmark rays then ask CGAL's exact predicates). A decided query finds exactly the faces
// that exact predicates find, and its crossing points are computed with the formula of
// CGAL's Segment_3 / Triangle_3 intersection (supporting plane through the three corners,
// line through the segment's ends), so they agree with CGAL's to the bit.
#pragma once

#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "mesh/mesh.h"

namespace workspan {

/// How MeshQuery prepares a mesh.
struct MeshQueryOptions {
  /// True: the mesh must be closed and manifold (every edge shared by exactly two faces), and
  /// signed_distance / inside are available. False: any mesh (an open one, or one with
  /// non-finite vertices), for closest points, unsigned distances and segment crossings only;
  /// nothing is checked.
  bool closed = true;
  /// How the constructor's errors name the mesh, e.g. "the slave boundary mesh".
  std::string name = "the mesh";
};

/// One crossing of a segment with a face.
struct MeshHit {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< where the segment crosses the face
  double t = 0.0;  ///< position along the segment, 0 at its start, 1 at its end
  int face = -1;   ///< row of the face in the mesh
};

class MeshQuery {
 public:
  /// @param[in] mesh  triangle mesh (the query keeps its own copy). With options.closed (the
  ///                  default), throws InputError when it has no faces, non-finite vertices, a
  ///                  face index outside its vertex list, or an edge not shared by exactly two
  ///                  faces. A mesh from outside should pass require_enclosing_boundary
  ///                  (mesh/check.h) first.
  explicit MeshQuery(const TriangleMesh& mesh, const MeshQueryOptions& options = {});

  /// The same mesh in the frame q = (p - centre) ./ scale (every scale > 0), on this query's
  /// hierarchy: the vertices mapped by that formula, the faces' normals computed there, and the
  /// hierarchy's boxes mapped, not built again (the map is monotone in each coordinate, so a
  /// mapped box is the box of the mapped faces). Its queries take and give frame coordinates.
  /// Its segment crossings and distances are, bit for bit, those of a query built on the mapped
  /// vertices; of two faces exactly as near to a point, closest_point (and signed_distance's
  /// point) takes the one its walk meets first, so there it may give the other face's point, a
  /// point of their shared edge equal to rounding. The landmark rays and the deepest point,
  /// which ask only crossings and distances, search their normalised frames this way on the
  /// pipeline's query.
  MeshQuery in_frame(const Eigen::Vector3d& centre, const Eigen::Vector3d& scale,
                     const MeshQueryOptions& options) const;

  /// Signed distance from `p` to the surface (negative inside), and the closest surface point
  /// in `closest` when it is not null. Closed meshes only. No heap allocation.
  double signed_distance(const Eigen::Vector3d& p, Eigen::Vector3d* closest = nullptr) const;

  /// signed_distance(p) searched with the face `hint` names (a face near `p`, e.g. the one the
  /// previous point of a sequence found; -1 for none) as a bound: the same distance, bit for
  /// bit, in fewer steps where that face is near, since every part of the hierarchy farther
  /// than it is left out (the search is otherwise the one of signed_distance, so of two faces
  /// exactly as near it finds the same one). `hint` gets the face found. Closed meshes only.
  double signed_distance(const Eigen::Vector3d& p, int& hint) const;

  /// True when `p` lies inside or on the surface (signed_distance(p) <= 0). Closed meshes only.
  bool inside(const Eigen::Vector3d& p) const { return signed_distance(p) <= 0.0; }

  /// Squared distance from `p` to the surface. No heap allocation.
  double squared_distance(const Eigen::Vector3d& p) const;

  /// The point of the surface closest to `p`. No heap allocation.
  Eigen::Vector3d closest_point(const Eigen::Vector3d& p) const;

  /// Every crossing of the segment from `a` to `b` with a face, sorted by t (a crossing through
  /// an edge or a vertex is reported by each face there). Returns false when the query is
  /// undecided (see the top of this file): `hits` then holds no meaningful answer and the
  /// caller decides with exact predicates. Degenerate (zero-area) faces never count as crossed;
  /// one near the segment makes the query undecided.
  bool segment_hits(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                    std::vector<MeshHit>& hits) const;

  /// The crossing nearest to `a` along the segment from `a` to `b`, in `hit`; `found` says
  /// whether there is one. Returns false when undecided, as segment_hits.
  bool first_hit(const Eigen::Vector3d& a, const Eigen::Vector3d& b, MeshHit& hit,
                 bool& found) const;

  /// Every face whose box in the hierarchy the segment from `a` to `b` meets, widened as
  /// segment_hits widens it, in the order segment_hits visits them (into `faces`, cleared
  /// first): every face the segment touches is among them. For a caller that decides the
  /// crossings itself, with exact predicates (inside(), mesh/exact/measures.h).
  void segment_faces(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                     std::vector<int>& faces) const;

  /// All crossings of the ray origin + s u, s in [0, length] (u need not be unit): segment_hits
  /// of the segment from `origin` to origin + length u.
  bool ray_hits(const Eigen::Vector3d& origin, const Eigen::Vector3d& u, double length,
                std::vector<MeshHit>& hits) const {
    return segment_hits(origin, Eigen::Vector3d(origin + length * u), hits);
  }

  const TriangleMesh& mesh() const { return mesh_; }
  bool closed() const { return closed_; }

 private:
  struct Node {
    Eigen::Vector3d lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Zero();  // bounding box
    int first = 0, count = 0;   // leaf: faces order_[first, first+count); inner: count = 0
    int left = -1, right = -1;  // children (inner nodes)
  };
  MeshQuery() = default;
  // The faces' normals, centroids and pseudo-normals, the closed check and the walk's margin.
  void prepare_faces(const std::string& name);
  // planes_, once order_ is final.
  void prepare_planes();
  // The subtree of faces order_[first, first + count) at nodes_[index] on; returns the index
  // after its last node. It may start up to `spare` threads (and takes them off it).
  int build(int index, int first, int count, int depth, int& spare);
  // Whether face f is nearer to p than best_d2 (best_* then updated).
  bool closest_in_face(int f, const Eigen::Vector3d& p, double& best_d2,
                       Eigen::Vector3d& best_point, const Eigen::Vector3d*& best_normal) const;
  // The closest point and its feature's pseudo-normal (null for an open mesh). Nodes farther
  // than `bound` (an upper bound of the distance, with room for rounding) are left out; `face`,
  // when not null, gets the closest face (-1 where none).
  double closest(const Eigen::Vector3d& p, Eigen::Vector3d& point, const Eigen::Vector3d*& normal,
                 double bound = std::numeric_limits<double>::infinity(), int* face = nullptr) const;
  // The bound of closest() from face f's distance to p (infinity for no face): above it by
  // far more than the rounding of the distances and boxes compared with it.
  double hint_bound(int f, const Eigen::Vector3d& p) const;
  // A point farther than kFarDiagonals box diagonals from the mesh's box is searched from the
  // point at that distance on the line from the box's centre to it (`from`; true then): the
  // region tests of closest_in_face cancel catastrophically about 1e8 edge lengths away (a point
  // 1e11 m from a 10 cm pot came out inside, and apply --clamp kept it). The point found is on
  // the mesh, near the true closest one; distances are measured from the point itself, and its
  // sign is + (outside a closed mesh's box is outside the mesh).
  static constexpr double kFarDiagonals = 1e3;
  bool far_search_point(const Eigen::Vector3d& p, Eigen::Vector3d& from) const;
  // One face against the segment: 1 crossed (point filled), 0 not, -1 undecided.
  int cross_face(int f, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                 Eigen::Vector3d& point) const;
  template <typename Visit>
  bool walk_segment(const Eigen::Vector3d& a, const Eigen::Vector3d& b, Visit&& visit) const;

  TriangleMesh mesh_;
  bool closed_ = true;
  bool finite_ = true;  // every vertex finite (build: the boxes of inner nodes from their children)
  double margin_ = 0.0;  // box inflation of the segment walk, above any rounding of its test
  std::vector<Node> nodes_;
  std::vector<int> order_;                      // face indices, grouped by leaf
  std::vector<Eigen::Vector3d> face_normal_;    // unit
  std::vector<Eigen::Vector3d> vertex_normal_;  // angle-weighted pseudo-normals (closed)
  std::vector<Eigen::Vector3d> edge_normal_;    // per face edge (3 per face): sum of the two faces
  std::vector<Eigen::Vector3d> centroid_;
  // Per place in order_ (leaf by leaf, as closest() reads them): a corner of the face, its
  // unit normal and the bound on the rounding of its plane distance (prepare_planes), for a
  // test that leaves out a face whose plane is already farther than the nearest face found.
  struct FacePlane {
    double ax, ay, az, nx, ny, nz, slope, slack;
  };
  std::vector<FacePlane> planes_;
};

}  // namespace workspan
