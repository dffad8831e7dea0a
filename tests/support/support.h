// SPDX-License-Identifier: GPL-3.0-or-later
// Helpers shared by the tests: a scratch folder per test and running the workspan binary.
#pragma once

#include <sys/resource.h>
#include <sys/types.h>

#include <Eigen/Core>
#include <cstring>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

#include "common/error.h"
#include "mesh/mesh.h"

namespace workspan::test {

/// A fresh empty folder, removed when the object goes out of scope.
class ScratchDir {
 public:
  ScratchDir();
  ~ScratchDir();
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }
  /// Names of the files in the folder (for "no partial output" checks).
  std::size_t file_count() const;

 private:
  std::filesystem::path path_;
};

struct RunResult {
  int exit_code = -1;  ///< the process's exit status; 128+N when killed by signal N
  std::string out;     ///< standard output
  std::string err;     ///< standard error
};

/// Run `workspan <args>` (args are passed through /bin/sh, quote as needed) in `cwd`.
RunResult run_workspan(const std::string& args, const std::filesystem::path& cwd = ".");

/// Start `workspan <args>` in `cwd` as a child process, SIGINT, SIGTERM and SIGPIPE at their
/// defaults as a shell starts it (a test's signals reach it); the pid, to signal and wait for.
/// No shell: each argument as it is. Standard output goes to `out_fd` (-1: /dev/null), standard
/// error to the file `err_file` in `cwd` (empty: /dev/null).
pid_t start_workspan(const std::filesystem::path& cwd, const std::vector<std::string>& args,
                     int out_fd = -1, const std::string& err_file = "");

/// A file size limit (ulimit -f) of `bytes` for the processes started while it lives.
class FileSizeLimit {
 public:
  explicit FileSizeLimit(rlim_t bytes) {
    ::getrlimit(RLIMIT_FSIZE, &old_);
    rlimit limit = old_;
    limit.rlim_cur = bytes;
    ::setrlimit(RLIMIT_FSIZE, &limit);
  }
  ~FileSizeLimit() { ::setrlimit(RLIMIT_FSIZE, &old_); }
  FileSizeLimit(const FileSizeLimit&) = delete;
  FileSizeLimit& operator=(const FileSizeLimit&) = delete;

 private:
  rlimit old_{};
};

/// Write `text` to `path`.
void write_text(const std::filesystem::path& path, const std::string& text);
/// The whole file as text.
std::string read_text(const std::filesystem::path& path);

/// `bytes` in base64 with padding (RFC 4648), as a data URI holds them.
std::string base64(const std::string& bytes);

/// A GLB container (glTF 2.0 binary): the 12-byte header, `json` as the JSON chunk (padded
/// with spaces) and `bin` as the BIN chunk (padded with zeros).
std::string glb(std::string json, std::string bin);

/// Append the bytes of `value` to `out` in the machine's order (the test machines are
/// little-endian, as binary PLY, STL and GLB files are here).
template <typename T>
void append_le(std::string& out, T value) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  out.append(bytes, sizeof(T));
}

/// #n by 3 points, each coordinate offset + uniform in [-half, half], drawn from
/// std::mt19937(seed) in storage order (the x column first).
Eigen::MatrixX3d random_points(int n, unsigned seed, double half = 1.0, double offset = 0.0);

/// #n by 3 points, coordinate d offset(d) + scale * uniform in [-1, 1], drawn from
/// std::mt19937(seed) point by point (x, y, z of row 0 first).
Eigen::MatrixX3d random_rows(int n, unsigned seed, double scale = 1.0,
                             const Eigen::Vector3d& offset = Eigen::Vector3d::Zero());

/// True when a and b have the same shape and the same bits (not only equal values).
bool same_bits(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b);

/// Path of a file in the source tree (for shipped datasets).
std::filesystem::path source_path(const std::string& relative);

/// The message of the E that f throws, "" when it throws nothing, and a marked message when
/// it throws another exception (Catch2 2.13 has no CHECK_THROWS_WITH_AS).
template <class E = workspan::InputError, class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("<other exception> ") + e.what();
  }
  return "";
}

/// error_of(workspan::read_point_file(path)): the message of the InputError that reading the
/// point file throws, "" when it reads.
std::string point_error(const std::filesystem::path& path);

/// Write `bytes` to `path`, then error_of(workspan::read_mesh(path)): what the mesh reader
/// says of that file, "" when it reads.
std::string written_mesh_error(const std::filesystem::path& path, const std::string& bytes);

/// a and b as one mesh (b's vertex indices shifted past a's): a mesh of several shells.
TriangleMesh joined(const TriangleMesh& a, const TriangleMesh& b);

}  // namespace workspan::test
