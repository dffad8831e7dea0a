// SPDX-License-Identifier: GPL-3.0-or-later
// A flat hash table keyed by mesh edges, for the mesh code's per-edge bookkeeping.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace workspan {

/// An edge (lo, hi) of vertex indices >= 0 as one key.
inline std::uint64_t edge_key(int a, int b) {
  return (std::uint64_t(std::min(a, b)) << 32) | std::uint32_t(std::max(a, b));
}

/// Edge key -> int, open addressing with linear probing. Mesh code looks up every edge of
/// every face, and std::unordered_map's node per entry made those lookups most of the time of
/// refine_by_image (common/subdivide.h). Keys are edge_key()s, never kEmpty.
class EdgeTable {
 public:
  explicit EdgeTable(std::size_t expected = 16) { reset(expected); }
  /// Empty the table, sized for `expected` entries.
  void reset(std::size_t expected) {
    std::size_t cap = 16;
    while (cap < 2 * expected) cap *= 2;
    keys_.assign(cap, kEmpty);
    values_.resize(cap);
    size_ = 0;
  }
  /// The value of `key`, or nullptr.
  const int* find(std::uint64_t key) const {
    for (std::size_t i = slot(key);; i = (i + 1) & (keys_.size() - 1)) {
      if (keys_[i] == key) return &values_[i];
      if (keys_[i] == kEmpty) return nullptr;
    }
  }
  bool contains(std::uint64_t key) const { return find(key) != nullptr; }
  /// Insert key -> value unless the key is there; true when inserted. The value in the table
  /// (the new one or the one already there) in `*value_out` when not null.
  bool try_emplace(std::uint64_t key, int value, int* value_out = nullptr) {
    if (2 * (size_ + 1) > keys_.size()) grow();
    std::size_t i = slot(key);
    for (; keys_[i] != kEmpty; i = (i + 1) & (keys_.size() - 1)) {
      if (keys_[i] == key) {
        if (value_out) *value_out = values_[i];
        return false;
      }
    }
    keys_[i] = key;
    values_[i] = value;
    ++size_;
    if (value_out) *value_out = value;
    return true;
  }

 private:
  static constexpr std::uint64_t kEmpty = ~std::uint64_t(0);
  std::size_t slot(std::uint64_t key) const {
    return std::size_t((key * 0x9E3779B97F4A7C15ull) >> 32) & (keys_.size() - 1);
  }
  void grow() {
    std::vector<std::uint64_t> keys;
    std::vector<int> values;
    keys.swap(keys_);
    values.swap(values_);
    keys_.assign(2 * keys.size(), kEmpty);
    values_.resize(keys_.size());
    size_ = 0;
    for (std::size_t i = 0; i < keys.size(); ++i)
      if (keys[i] != kEmpty) try_emplace(keys[i], values[i]);
  }
  std::vector<std::uint64_t> keys_;
  std::vector<int> values_;
  std::size_t size_ = 0;
};

}  // namespace workspan
