// SPDX-License-Identifier: GPL-3.0-or-later
// Reading input files within stated limits (docs/command-line.md, limits).
//
// Every reader opens its file through these checks, so an input that never ends (a
// character device such as /dev/zero, a FIFO) or one too large to finish in reasonable time
// and memory is refused with one line naming the file, instead of hanging or running out of
// memory.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

namespace workspan {

/// Largest input file any reader accepts: 1 GiB.
inline constexpr std::uintmax_t kMaxInputBytes = std::uintmax_t{1} << 30;

/// Longest line a text reader accepts (CSV, XYZ): 1 MiB.
inline constexpr std::size_t kMaxLineBytes = std::size_t{1} << 20;

/// Throw InputError unless `path` names a regular file (through symlinks) of at most
/// kMaxInputBytes bytes. `what` names the kind of file in the message ("point file").
void check_input_file(const std::filesystem::path& path, const std::string& what);

/// check_input_file, then the whole file as bytes. Throws InputError on a read error.
std::string read_input_file(const std::filesystem::path& path, const std::string& what);

/// The command line's guard against writing over an input (`map --master m.csv -o m.csv`):
/// once on, check_input_file notes the identity (device and inode) of every file it accepts,
/// and the outputs (common/output.h) refuse a destination that is one of them. Off by default:
/// a program that links the library may rewrite a file it has read.
void track_inputs(bool on);

/// When inputs are tracked and `path` is a file read as one (by identity: another spelling or
/// a link to it too), the path it was read under.
std::optional<std::string> tracked_input(const std::filesystem::path& path);

}  // namespace workspan
