// SPDX-License-Identifier: GPL-3.0-or-later
// ctest bench_support: the peer runner (argument vectors reach the peer as they are, output
// through the pipe, a missing or failing peer and a timeout each said in one line), the
// timing helpers, the command line and the header lines of the tables; a signal ends the
// running peers and removes the scratch folders (interrupt.h).
#include <catch2/catch.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "bench_support/args.h"
#include "bench_support/first_touch.h"
#include "bench_support/interrupt.h"
#include "bench_support/machine.h"
#include "bench_support/peer.h"
#include "bench_support/tables.h"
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

TEST_CASE("probe_first_touch times fresh mappings of both page kinds") {
  const workspan::bench::FirstTouch t = workspan::bench::probe_first_touch(std::size_t(4) << 20, 3);
  // Each a real time: positive (a failed mapping is -1) and far below a second for 4 MiB.
  CHECK(t.small_pages_s > 0.0);
  CHECK(t.small_pages_s < 1.0);
  CHECK(t.huge_pages_s > 0.0);
  CHECK(t.huge_pages_s < 1.0);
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

TEST_CASE("a signal that ends a benchmark ends its peer and removes its scratch folder") {
  namespace fs = std::filesystem;
  const fs::path scratch =
      fs::temp_directory_path() / ("workspan-test-interrupt-" + std::to_string(::getpid()));
  const fs::path pid_file = fs::temp_directory_path() /
                            ("workspan-test-interrupt-" + std::to_string(::getpid()) + ".pid");
  const fs::path out =
      fs::temp_directory_path() / ("workspan-test-interrupt-out-" + std::to_string(::getpid()));
  fs::remove_all(scratch);
  fs::remove_all(out);
  fs::remove(pid_file);
  for (const int sig : {SIGTERM, SIGINT}) {
    CAPTURE(sig);
    const pid_t bench = ::fork();
    REQUIRE(bench >= 0);
    if (bench == 0) {  // a benchmark: a scratch folder with a file and a folder in it, a peer
      fs::create_directories(scratch / "inputs" / "deeper");
      std::ofstream(scratch / "inputs" / "deeper" / "a.csv") << "x,y,z\n";
      std::ofstream(scratch / "b.json") << "{}";
      const RemovedWhenDone removed{scratch};
      make_out_folder(out / "tables");  // its --out, made here: removed again while empty
      run_peer({"/bin/sh", "-c", "echo $$ > " + pid_file.string() + "; exec sleep 30"});
      ::_exit(0);  // not reached: the signal ends it first
    }
    pid_t peer = 0;
    for (int i = 0; i < 200 && peer == 0; ++i) {  // up to 10 s for the peer to start
      std::ifstream in(pid_file);
      if (!(in >> peer)) peer = 0;
      if (peer == 0) ::usleep(50 * 1000);
    }
    REQUIRE(peer > 0);
    // Was: the benchmark died at once, its scratch folder stayed and `sleep 30` ran on.
    ::kill(bench, sig);
    int status = 0;
    REQUIRE(::waitpid(bench, &status, 0) == bench);
    CHECK((WIFSIGNALED(status) && WTERMSIG(status) == sig));
    CHECK_FALSE(fs::exists(scratch));
    CHECK_FALSE(fs::exists(out));
    CHECK((::kill(peer, 0) != 0 && errno == ESRCH));  // reaped by the benchmark, gone
    fs::remove(pid_file);
  }
}

TEST_CASE("remove_tree_in_handler removes a folder tree, a file, and nothing there") {
  namespace fs = std::filesystem;
  const fs::path root =
      fs::temp_directory_path() / ("workspan-test-tree-" + std::to_string(::getpid()));
  fs::create_directories(root / "a" / "b" / "c");
  for (int i = 0; i < 300; ++i)  // more entries than one read of the listing holds
    std::ofstream(root / "a" / ("file-with-a-long-name-" + std::to_string(i) + ".csv")) << i;
  std::ofstream(root / "a" / "b" / "c" / "d.txt") << "d";
  fs::create_symlink("/", root / "a" / "link");  // removed, not followed
  CHECK(remove_tree_in_handler(root.c_str()));
  CHECK_FALSE(fs::exists(root));
  CHECK(fs::exists("/bin/sh"));
  CHECK(remove_tree_in_handler(root.c_str()));  // nothing there: done
  std::ofstream(root.string() + ".f") << "f";
  CHECK(remove_tree_in_handler((root.string() + ".f").c_str()));
  CHECK_FALSE(fs::exists(root.string() + ".f"));
}
