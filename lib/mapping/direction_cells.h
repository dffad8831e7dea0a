// SPDX-License-Identifier: GPL-3.0-or-later
// A cube map over the sphere of directions, for per-cell candidate lists: the facets of a hull
// that can matter in a cell (hull_radius.h), the compactly supported bumps that reach it
// (radial.h). An evaluation looks up its cell and visits only that cell's list.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace workspan {

/// 6 faces of kCells x kCells cells; each has a centre direction and a chordal radius that
/// covers the cell (every unit u in the cell has |u - centre| <= radius).
struct DirectionCells {
  static constexpr int kCells = 16;  ///< cells per face edge
  static constexpr int kCount = 6 * kCells * kCells;
  Eigen::Matrix3Xd centres;  ///< 3 by kCount unit directions
  Eigen::VectorXd radius;    ///< kCount chordal radii

  /// The cell of a unit direction (any nonzero vector).
  static int cell_of(const Eigen::Vector3d& u) { return cell_of(u, kCells); }
  /// The same on a coarser map of `cells_per_edge` cells per face edge: cell (face, i, j)
  /// there covers cells (face, i k + a, j k + b), 0 <= a, b < k, of the fine map, k =
  /// kCells / cells_per_edge.
  static int cell_of(const Eigen::Vector3d& u, int cells_per_edge);
  /// The one table (built once, thread-safe).
  static const DirectionCells& get();
  /// A table of `cells_per_edge` cells per face edge (centres and radii as above).
  static DirectionCells build(int cells_per_edge);
};

/// Per-cell candidate lists in structure-of-arrays form: the entries of cell c are
/// [first[c], first[c] + count[c]), count a multiple of kBlock (0 for a cell without any), and
/// the first live[c] of them the cell's candidates. Padding entries repeat the cell's first
/// candidate and have index -1.
struct CellLists {
  static constexpr int kBlock = 4;
  std::vector<int> first, count, live;
  std::vector<int> index;       ///< the candidate's row in the source, -1 for padding
  std::vector<double> x, y, z;  ///< the candidate's direction or plane

  /// @param[in] items       #n by 3 rows (directions or planes)
  /// @param[in] candidates  per cell, the rows of `items` to visit there, in order
  CellLists(const Eigen::MatrixX3d& items, const std::vector<std::vector<int>>& candidates);
  CellLists() = default;
  bool empty() const { return first.empty(); }
  /// Start fetching cell c's coordinates (and its entries of `extra`, an array laid out as the
  /// coordinates) into the cache: a hint that changes no result. A call in a cell not visited
  /// lately otherwise waits on the lines of its lists one after the other.
  void prefetch(int c, const double* extra = nullptr) const;
};

}  // namespace workspan
