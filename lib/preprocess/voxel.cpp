// SPDX-License-Identifier: GPL-3.0-or-later
#include "preprocess/voxel.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>

#include "common/error.h"
#include "common/format.h"
#include "preprocess/pcl_filter.h"

namespace workspan {

namespace {

void check_leaf(const Eigen::Ref<const Eigen::MatrixX3d>& P, double leaf) {
  if (!(leaf > 0.0) || !std::isfinite(leaf)) {
    throw InputError("voxel down-sampling: leaf = " + format_g(leaf, 6) +
                     "; use a voxel edge > 0 in metres (0.002 is the default)");
  }
  if (!P.allFinite()) throw InputError("voxel down-sampling: a position is NaN or infinite");
}

struct Keyed {
  std::int64_t key[3];
  Eigen::Index row;
};

std::vector<Eigen::Index> voxel_fast(const Eigen::Ref<const Eigen::MatrixX3d>& P, double leaf) {
  const double limit = 0x1p62;
  const Eigen::Index n = P.rows();
  if (n == 0) return {};
  std::vector<std::int64_t> key(static_cast<std::size_t>(3 * n));
  std::int64_t lo[3], hi[3];
  for (int a = 0; a < 3; ++a) {
    lo[a] = std::numeric_limits<std::int64_t>::max();
    hi[a] = std::numeric_limits<std::int64_t>::min();
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    for (int a = 0; a < 3; ++a) {
      const double v = std::floor(P(i, a) / leaf);
      if (std::abs(v) > limit) {
        throw InputError("voxel down-sampling: coordinate " + format_g(P(i, a), 6) + " / leaf " +
                         format_g(leaf, 6) + " exceeds a 64-bit voxel index; use a larger leaf");
      }
      const auto k = static_cast<std::int64_t>(v);
      key[static_cast<std::size_t>(3 * i + a)] = k;
      lo[a] = std::min(lo[a], k);
      hi[a] = std::max(hi[a], k);
    }
  }
  const auto centre_distance = [&](Eigen::Index i) {
    double d = 0.0;
    for (int a = 0; a < 3; ++a) {
      const double c = (static_cast<double>(key[static_cast<std::size_t>(3 * i + a)]) + 0.5) * leaf;
      d += (P(i, a) - c) * (P(i, a) - c);
    }
    return d;
  };
  double span[3];
  double voxels = 1.0;
  for (int a = 0; a < 3; ++a) {
    span[a] = static_cast<double>(hi[a] - lo[a]) + 1.0;
    voxels *= span[a];
  }
  std::vector<char> keep(static_cast<std::size_t>(n), 0);
  if (voxels < 0x1p63) {
    // The voxel's linear index in the bounding box fits 64 bits: an open-addressing hash
    // table from that index to the best sample so far, one pass (no sort). The table grows
    // with the voxels actually hit (far fewer than the samples), so it stays in cache, and a
    // recording's consecutive samples mostly share a voxel, so the last one is remembered.
    const auto sx = static_cast<std::uint64_t>(span[0]), sy = static_cast<std::uint64_t>(span[1]);
    struct Slot {
      std::uint64_t cell = 0;
      Eigen::Index best = -1;  // -1: empty
      double distance = 0.0;   // of best from its voxel's centre
    };
    std::vector<Slot> table(1024);
    std::size_t used = 0;
    const auto slot_of = [&](std::uint64_t cell) {
      std::size_t h =
          static_cast<std::size_t>((cell * 0x9E3779B97F4A7C15ull) >> 17) & (table.size() - 1);
      while (table[h].best >= 0 && table[h].cell != cell) h = (h + 1) & (table.size() - 1);
      return h;
    };
    std::uint64_t last_cell = 0;
    std::size_t last_slot = table.size();  // none yet
    for (Eigen::Index i = 0; i < n; ++i) {
      const std::int64_t* k = &key[static_cast<std::size_t>(3 * i)];
      const std::uint64_t cell = static_cast<std::uint64_t>(k[0] - lo[0]) +
                                 sx * (static_cast<std::uint64_t>(k[1] - lo[1]) +
                                       sy * static_cast<std::uint64_t>(k[2] - lo[2]));
      const double d = centre_distance(i);
      if (last_slot < table.size() && cell == last_cell) {
        // Rows come in ascending order: a strict '<' keeps the earliest on a tie.
        if (d < table[last_slot].distance) table[last_slot] = {cell, i, d};
        continue;
      }
      std::size_t h = slot_of(cell);
      if (table[h].best < 0) {
        table[h] = {cell, i, d};
        if (2 * ++used > table.size()) {  // keep the load under 1/2
          std::vector<Slot> old(2 * table.size());
          old.swap(table);
          for (const Slot& e : old)
            if (e.best >= 0) table[slot_of(e.cell)] = e;
          h = slot_of(cell);
        }
      } else if (d < table[h].distance) {
        table[h] = {cell, i, d};
      }
      last_cell = cell;
      last_slot = h;
    }
    for (const Slot& e : table) {
      if (e.best >= 0) keep[static_cast<std::size_t>(e.best)] = 1;
    }
  } else {
    // Many voxels: sort the samples by voxel, then pick per run.
    std::vector<Keyed> keyed(static_cast<std::size_t>(n));
    for (Eigen::Index i = 0; i < n; ++i) {
      Keyed& k = keyed[static_cast<std::size_t>(i)];
      for (int a = 0; a < 3; ++a) k.key[a] = key[static_cast<std::size_t>(3 * i + a)];
      k.row = i;
    }
    std::sort(keyed.begin(), keyed.end(), [](const Keyed& a, const Keyed& b) {
      if (a.key[0] != b.key[0]) return a.key[0] < b.key[0];
      if (a.key[1] != b.key[1]) return a.key[1] < b.key[1];
      if (a.key[2] != b.key[2]) return a.key[2] < b.key[2];
      return a.row < b.row;
    });
    for (std::size_t begin = 0; begin < keyed.size();) {
      std::size_t end = begin + 1;
      while (end < keyed.size() && keyed[end].key[0] == keyed[begin].key[0] &&
             keyed[end].key[1] == keyed[begin].key[1] && keyed[end].key[2] == keyed[begin].key[2])
        ++end;
      Eigen::Index best = keyed[begin].row;
      double best_d = centre_distance(best);
      for (std::size_t j = begin + 1; j < end; ++j) {
        const double d = centre_distance(keyed[j].row);
        if (d < best_d) {
          best_d = d;
          best = keyed[j].row;
        }
      }
      keep[static_cast<std::size_t>(best)] = 1;
      begin = end;
    }
  }
  std::vector<Eigen::Index> kept;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (keep[static_cast<std::size_t>(i)]) kept.push_back(i);
  }
  return kept;
}

/// PCL's voxel index of a coordinate, computed as PCL does (float times inverse leaf).
std::int64_t pcl_voxel(float v, float inverse_leaf) {
  return static_cast<std::int64_t>(std::floor(v * inverse_leaf));
}

/// Split `rows` into blocks each spanning at most 2^31 - 1 of PCL's voxels (the int32 index
/// of UniformSampling and VoxelGrid), cutting between voxels so that no voxel is shared.
void split_for_pcl(const std::vector<Eigen::Vector3f>& points, float inverse_leaf,
                   std::vector<Eigen::Index> rows, std::vector<std::vector<Eigen::Index>>& blocks) {
  std::int64_t lo[3], hi[3];
  for (int a = 0; a < 3; ++a) {
    lo[a] = std::numeric_limits<std::int64_t>::max();
    hi[a] = std::numeric_limits<std::int64_t>::min();
  }
  for (const Eigen::Index r : rows) {
    for (int a = 0; a < 3; ++a) {
      const std::int64_t v = pcl_voxel(points[static_cast<std::size_t>(r)][a], inverse_leaf);
      lo[a] = std::min(lo[a], v);
      hi[a] = std::max(hi[a], v);
    }
  }
  double count = 1.0;
  int widest = 0;
  for (int a = 0; a < 3; ++a) {
    count *= static_cast<double>(hi[a] - lo[a] + 1);
    if (hi[a] - lo[a] > hi[widest] - lo[widest]) widest = a;
  }
  if (count <= static_cast<double>(std::numeric_limits<std::int32_t>::max())) {
    blocks.push_back(std::move(rows));
    return;
  }
  const std::int64_t mid = lo[widest] + (hi[widest] - lo[widest]) / 2;
  std::vector<Eigen::Index> left, right;
  for (const Eigen::Index r : rows) {
    (pcl_voxel(points[static_cast<std::size_t>(r)][widest], inverse_leaf) <= mid ? left : right)
        .push_back(r);
  }
  rows.clear();
  rows.shrink_to_fit();
  split_for_pcl(points, inverse_leaf, std::move(left), blocks);
  split_for_pcl(points, inverse_leaf, std::move(right), blocks);
}

std::vector<Eigen::Index> voxel_pcl(const Eigen::Ref<const Eigen::MatrixX3d>& P, double leaf,
                                    std::size_t& block_count) {
  const auto inverse_leaf = static_cast<float>(1.0 / leaf);
  std::vector<Eigen::Vector3f> points(static_cast<std::size_t>(P.rows()));
  const double limit = static_cast<double>(std::numeric_limits<std::int32_t>::max());
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    points[static_cast<std::size_t>(i)] = P.row(i).transpose().cast<float>();
    for (int a = 0; a < 3; ++a) {
      if (std::abs(std::floor(points[static_cast<std::size_t>(i)][a] * inverse_leaf)) >= limit) {
        throw InputError("voxel down-sampling: coordinate " + format_g(P(i, a), 6) + " / leaf " +
                         format_g(leaf, 6) +
                         " exceeds PCL's 32-bit voxel index; use the fast backend or a larger "
                         "leaf, or move the cloud nearer the origin");
      }
    }
  }
  std::vector<Eigen::Index> all(static_cast<std::size_t>(P.rows()));
  for (Eigen::Index i = 0; i < P.rows(); ++i) all[static_cast<std::size_t>(i)] = i;
  std::vector<std::vector<Eigen::Index>> blocks;
  split_for_pcl(points, inverse_leaf, std::move(all), blocks);
  block_count = blocks.size();

  std::vector<Eigen::Index> kept;
  for (const std::vector<Eigen::Index>& block : blocks) {
    std::vector<float> xyz(3 * block.size());
    for (std::size_t j = 0; j < block.size(); ++j) {
      const Eigen::Vector3f& p = points[static_cast<std::size_t>(block[j])];
      for (int a = 0; a < 3; ++a) xyz[3 * j + std::size_t(a)] = p[a];
    }
    for (const Eigen::Index j : run_pcl_filter(kWorkspanPclUniform, xyz, leaf, 0.0))
      kept.push_back(block[static_cast<std::size_t>(j)]);
  }
  std::sort(kept.begin(), kept.end());
  return kept;
}

}  // namespace

double voxel_count(const Eigen::Ref<const Eigen::MatrixX3d>& P, double leaf) {
  if (P.rows() == 0) return 0.0;
  const Eigen::RowVector3d lo = P.colwise().minCoeff();
  const Eigen::RowVector3d hi = P.colwise().maxCoeff();
  double count = 1.0;
  for (int a = 0; a < 3; ++a) {
    count *= std::floor(hi[a] / leaf) - std::floor(lo[a] / leaf) + 1.0;
  }
  return count;
}

FilterResult voxel_downsample(const Eigen::Ref<const Eigen::MatrixX3d>& P, const VoxelOptions& o) {
  check_leaf(P, o.leaf);
  FilterResult r;
  r.report.step = "voxel";
  r.report.parameters = "leaf=" + format_g(o.leaf, 6);
  r.report.input_count = P.rows();
  if (o.backend == FilterBackend::Pcl) {
    std::size_t blocks = 0;
    r.kept = voxel_pcl(P, o.leaf, blocks);
    r.report.note = "PCL UniformSampling";
    if (blocks > 1) {
      r.report.note += ", in " + std::to_string(blocks) + " blocks: the bounding box holds " +
                       format_g(voxel_count(P, o.leaf), 6) + " voxels, more than PCL's int32 index";
    }
  } else {
    r.kept = voxel_fast(P, o.leaf);
  }
  r.report.kept_count = static_cast<Eigen::Index>(r.kept.size());
  return r;
}

}  // namespace workspan
