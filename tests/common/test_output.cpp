// SPDX-License-Identifier: GPL-3.0-or-later
#include <catch2/catch.hpp>
#include <fstream>

#include "common/error.h"
#include "common/output.h"
#include "support/support.h"

using namespace workspan;
using workspan::test::ScratchDir;

TEST_CASE("output: staged files appear only on commit", "[common][output]") {
  ScratchDir dir;
  {
    OutputTransaction tx;
    const auto a = tx.stage(dir / "a.ply");
    const auto b = tx.stage(dir / "b.csv");
    CHECK(a.extension() == ".ply");
    CHECK(b.extension() == ".csv");
    std::ofstream(a) << "a";
    std::ofstream(b) << "b";
    CHECK_FALSE(std::filesystem::exists(dir / "a.ply"));
    tx.commit();
  }
  CHECK(workspan::test::read_text(dir / "a.ply") == "a");
  CHECK(workspan::test::read_text(dir / "b.csv") == "b");
  CHECK(dir.file_count() == 2);
}

TEST_CASE("output: a transaction that is not committed leaves nothing behind", "[common][output]") {
  ScratchDir dir;
  try {
    write_atomically(dir / "q.csv", [](const std::filesystem::path& tmp) {
      std::ofstream(tmp) << "half a file";
      throw ComputeError("failed halfway");
    });
  } catch (const ComputeError&) {
  }
  CHECK(dir.file_count() == 0);
}

TEST_CASE("output: a missing folder or a repeated name is an input error", "[common][output]") {
  ScratchDir dir;
  OutputTransaction tx;
  CHECK_THROWS_AS(tx.stage(dir / "no" / "such" / "q.csv"), InputError);
  CHECK_THROWS_AS(tx.stage(dir.path()), InputError);
  tx.stage(dir / "q.csv");
  CHECK_THROWS_AS(tx.stage(dir / "q.csv"), InputError);
  CHECK_THROWS_AS(tx.commit(), InputError);  // staged but never written
  CHECK(dir.file_count() == 0);
}
