// SPDX-License-Identifier: GPL-3.0-or-later
// A benchmark ended by a signal: SIGINT, SIGTERM or SIGHUP (Ctrl-C, kill, a closed terminal, or
// `workspan bench` ending, which sends its benchmark SIGTERM) end the peers it is running and
// remove its scratch folders before it dies, as a normal end does (their destructors, which a
// signal skips). Without this a SIGTERM left /tmp/workspan-bench-*-PID/ behind, and the peer
// (a workspan command, a Python script) ran on after the benchmark was gone.
//
// run_peer notes each peer while it runs and RemovedWhenDone each scratch folder (and
// write_tables its temporaries) while it exists; the handler is (re)installed at each note and
// passes the signal on to the one it replaced (workspan's own, common/output.h, which removes
// staged outputs), else dies by it.
#pragma once

#include <sys/types.h>

#include <filesystem>

namespace workspan::bench {

/// Seconds the handler waits for the peers it sent SIGTERM before it sends SIGKILL.
inline constexpr int kPeerGraceSeconds = 5;

/// Note a running peer (its process id) or a file or folder to remove; the slot to forget it
/// by, or -1 when none is free (up to 64 of each).
int note_peer(pid_t pid);
void forget_peer(int slot);
int note_scratch(const std::filesystem::path& path);
void forget_scratch(int slot);

/// Create the benchmark's output folder `dir` and its missing parents, each level made noted so
/// that a signal removes it again while it is empty (a benchmark stopped before its tables left
/// the folder it had made). Throws std::filesystem::filesystem_error as create_directories.
void make_out_folder(const std::filesystem::path& dir);

/// Remove `path` and everything under it with system calls that a signal handler may make
/// (no allocation): what the handler does to each scratch folder. Returns whether it is gone.
bool remove_tree_in_handler(const char* path);

}  // namespace workspan::bench
