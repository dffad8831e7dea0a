// SPDX-License-Identifier: GPL-3.0-or-later
// common/edge_table.h against std::map, through growth and repeated keys.
#include <catch2/catch.hpp>

#include <map>
#include <random>

#include "common/edge_table.h"

TEST_CASE("edge table: finds what was inserted, keeps the first value, grows", "[common]") {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> vertex(0, 3000);
  for (const std::size_t expected : {std::size_t(1), std::size_t(5000)}) {
    workspan::EdgeTable table(expected);  // 1: grows many times on the way
    std::map<std::uint64_t, int> reference;
    int wrong = 0;  // disagreements with the reference
    for (int k = 0; k < 20000; ++k) {
      const int a = vertex(rng), b = vertex(rng);
      const std::uint64_t key = workspan::edge_key(a, b);
      wrong += key != workspan::edge_key(b, a);
      int value = -1;
      const bool inserted = table.try_emplace(key, k, &value);
      const auto [it, fresh] = reference.try_emplace(key, k);
      wrong += inserted != fresh || value != it->second;
    }
    for (const auto& [key, value] : reference) {
      const int* found = table.find(key);
      wrong += found == nullptr || *found != value;
    }
    CHECK(wrong == 0);
    CHECK(reference.size() > 15000);  // mostly distinct keys: the table grew
    CHECK_FALSE(table.contains(workspan::edge_key(3001, 3002)));
    table.reset(10);
    CHECK_FALSE(table.contains(reference.begin()->first));
  }
}
