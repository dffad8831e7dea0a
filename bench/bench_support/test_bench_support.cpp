// SPDX-License-Identifier: GPL-3.0-or-later
// ctest bench_support: the peer runner (argument vectors reach the peer as they are, output
// through the pipe, a missing or failing peer and a timeout each said in one line), the
// timing helpers, the command line and the header lines of the tables.
#include <catch2/catch.hpp>
#include <chrono>
#include <sstream>
#include <string>
#include <vector>

#include "bench_support/args.h"
#include "bench_support/machine.h"
#include "bench_support/peer.h"
#include "bench_support/timing.h"

using namespace workspan::bench;

TEST_CASE("run_peer passes each argument as it is, no shell in between") {
  const PeerResult r = run_peer({"/bin/echo", "it's", "a b", "$HOME", "'q'"});
  CHECK(r.ok());
  CHECK(r.status == 0);
  CHECK(r.out == "it's a b $HOME 'q'\n");
}

TEST_CASE("run_peer merges or discards standard error") {
  const std::vector<std::string> both = {"/bin/sh", "-c", "echo out; echo err >&2"};
  PeerOptions o;
  o.stderr_to = PeerOptions::Stderr::Merge;
  CHECK(run_peer(both, o).out == "out\nerr\n");
  o.stderr_to = PeerOptions::Stderr::Discard;
  CHECK(run_peer(both, o).out == "out\n");
  o.discard_stdout = true;
  const PeerResult quiet = run_peer(both, o);
  CHECK(quiet.ok());
  CHECK(quiet.out.empty());
}

TEST_CASE("run_peer names a missing peer, a failing one and one that hangs") {
  const PeerResult missing = run_peer({"/nonexistent/python3", "script.py"});
  CHECK_FALSE(missing.ok());
  CHECK(missing.error.find("cannot start /nonexistent/python3") != std::string::npos);
  CHECK(missing.error.find("No such file") != std::string::npos);

  const PeerResult failing = run_peer({"/bin/sh", "-c", "echo partial; exit 3"});
  CHECK_FALSE(failing.ok());
  CHECK(failing.status == 3);
  CHECK(failing.out == "partial\n");
  CHECK(failing.error == "/bin/sh -c 'echo partial; exit 3' exited with status 3");

  PeerOptions o;
  o.timeout = 0.2;
  const auto t0 = Clock::now();
  const PeerResult hung = run_peer({"/bin/sleep", "30"}, o);
  CHECK(seconds_between(t0, Clock::now()) < 10.0);
  CHECK(hung.timed_out);
  CHECK(hung.error == "/bin/sleep 30 did not finish within 0.2 s (killed)");
}

TEST_CASE("median, percentile and time_median") {
  CHECK(median({3.0, 1.0, 2.0}) == 2.0);
  CHECK(median({1.0, 2.0}) == 2.0);  // the upper middle value
  std::vector<double> v;
  for (int i = 100; i >= 1; --i) v.push_back(i);
  CHECK(percentile(v, 50) == 50.0);
  CHECK(percentile(v, 99) == 99.0);
  CHECK(percentile(v, 99.9) == 100.0);
  int runs = 0;
  time_median([&] { ++runs; }, 3);
  CHECK(runs == 3);
  runs = 0;
  time_median([&] { ++runs; }, 1, 1e9, 5);
  CHECK(runs == 5);
}

TEST_CASE("Args: flags, options, usage") {
  bool quick = false;
  std::filesystem::path out = "results/bench";
  std::string hidden;
  Args args("workspan_bench_x");
  args.flag("--quick", quick)
      .option("--out", "DIR", out)
      .hidden_option("--child", [&](const std::string& v) { hidden = v; });
  CHECK(args.usage() == "usage: workspan_bench_x [--quick] [--out DIR]");
  std::vector<std::string> words = {"x", "--out", "/tmp/o", "--quick", "--child", "7"};
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  CHECK(args.parse(static_cast<int>(argv.size()), argv.data()));
  CHECK(quick);
  CHECK(out == "/tmp/o");
  CHECK(hidden == "7");
  CHECK_FALSE(args.parse(2, argv.data()));  // --out without its value
}

TEST_CASE("command_line, run_header and write_header") {
  const char* argv[] = {"/build/bin/workspan_bench_cli", "--quick", "--out", "/tmp/q"};
  CHECK(command_line("workspan_bench_cli", 4, argv) == "workspan_bench_cli --quick --out /tmp/q");
  CHECK(command_line("workspan_bench_cli", 1, argv) == "workspan_bench_cli");
  std::ostringstream out;
  write_header(out, {{"command", "x --quick"}, {"build type", "Release"}});
  CHECK(out.str() == "- command: x --quick\n- build type: Release\n");
  const Header h = run_header("x --quick", "0.10 0.20 0.30");
  REQUIRE(h.size() == 6);
  CHECK(h[0] == std::make_pair(std::string("command"), std::string("x --quick")));
  CHECK(h[2].second == machine());
  CHECK(h[3].second.rfind("0.10 0.20 0.30; at end ", 0) == 0);
  CHECK(h[5].first == "build type");
}
