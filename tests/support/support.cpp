// SPDX-License-Identifier: GPL-3.0-or-later
#include "support/support.h"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>

#include "io/mesh_io.h"
#include "io/points.h"

namespace workspan::test {

namespace fs = std::filesystem;

ScratchDir::ScratchDir() {
  std::random_device rd;
  const fs::path base = fs::temp_directory_path();
  for (int attempt = 0; attempt < 100; ++attempt) {
    fs::path candidate = base / ("workspan-test-" + std::to_string(rd()));
    if (fs::create_directory(candidate)) {
      path_ = candidate;
      return;
    }
  }
  throw std::runtime_error("cannot create a scratch folder");
}

ScratchDir::~ScratchDir() {
  std::error_code ignored;
  fs::remove_all(path_, ignored);
}

std::size_t ScratchDir::file_count() const {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& entry : fs::directory_iterator(path_)) ++n;
  return n;
}

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

std::string base64(const std::string& bytes) {
  static const char* digits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::size_t n = std::min<std::size_t>(3, bytes.size() - i);
    std::uint32_t v = 0;
    for (std::size_t k = 0; k < 3; ++k)
      v = (v << 8) | (k < n ? static_cast<unsigned char>(bytes[i + k]) : 0u);
    out += digits[(v >> 18) & 63];
    out += digits[(v >> 12) & 63];
    out += n > 1 ? digits[(v >> 6) & 63] : '=';
    out += n > 2 ? digits[v & 63] : '=';
  }
  return out;
}

std::string glb(std::string json, std::string bin) {
  while (json.size() % 4 != 0) json += ' ';
  while (bin.size() % 4 != 0) bin += '\0';
  std::string out = "glTF";
  append_le(out, std::uint32_t{2});
  append_le(out, static_cast<std::uint32_t>(12 + 8 + json.size() + 8 + bin.size()));
  append_le(out, static_cast<std::uint32_t>(json.size()));
  out += "JSON" + json;
  append_le(out, static_cast<std::uint32_t>(bin.size()));
  out += std::string("BIN\0", 4) + bin;
  return out;
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

RunResult run_workspan(const std::string& args, const fs::path& cwd) {
  ScratchDir capture;
  const fs::path out = capture / "stdout";
  const fs::path err = capture / "stderr";
  const std::string command = "cd '" + fs::absolute(cwd).string() + "' && '" WORKSPAN_EXE "' " +
                              args + " </dev/null >'" + out.string() + "' 2>'" + err.string() + "'";
  const int status = std::system(command.c_str());
  RunResult r;
  if (WIFEXITED(status)) {
    r.exit_code = WEXITSTATUS(status);
  } else if (WIFSIGNALED(status)) {
    r.exit_code = 128 + WTERMSIG(status);
  }
  r.out = read_text(out);
  r.err = read_text(err);
  return r;
}

pid_t start_workspan(const fs::path& cwd, const std::vector<std::string>& args, int out_fd,
                     const std::string& err_file) {
  std::vector<std::string> copies = args;
  std::vector<char*> argv;
  std::string exe = WORKSPAN_EXE;
  argv.push_back(exe.data());
  for (std::string& a : copies) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid != 0) return pid;  // the parent (or -1)
  for (const int sig : {SIGINT, SIGTERM, SIGPIPE}) ::signal(sig, SIG_DFL);
  if (::chdir(cwd.c_str()) != 0) ::_exit(99);
  const int null = ::open("/dev/null", O_WRONLY);
  ::dup2(out_fd >= 0 ? out_fd : null, 1);
  ::dup2(err_file.empty() ? null : ::open(err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644), 2);
  ::execv(exe.c_str(), argv.data());
  ::_exit(98);
}

fs::path source_path(const std::string& relative) {
  return fs::path(WORKSPAN_SOURCE_DIR) / relative;
}

Eigen::MatrixX3d random_points(int n, unsigned seed, double half, double offset) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-half, half);
  Eigen::MatrixX3d P(n, 3);
  for (Eigen::Index i = 0; i < P.size(); ++i) P.data()[i] = offset + u(rng);
  return P;
}

Eigen::MatrixX3d random_rows(int n, unsigned seed, double scale, const Eigen::Vector3d& offset) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::MatrixX3d P(n, 3);
  for (int i = 0; i < n; ++i)
    for (int d = 0; d < 3; ++d) P(i, d) = offset(d) + scale * u(rng);
  return P;
}

std::string point_error(const fs::path& path) {
  return error_of([&] { read_point_file(path); });
}

std::string written_mesh_error(const fs::path& path, const std::string& bytes) {
  write_text(path, bytes);
  return error_of([&] { read_mesh(path); });
}

bool same_bits(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0;
}

TriangleMesh joined(const TriangleMesh& a, const TriangleMesh& b) {
  TriangleMesh m;
  m.V.resize(a.V.rows() + b.V.rows(), 3);
  m.V << a.V, b.V;
  m.F.resize(a.F.rows() + b.F.rows(), 3);
  m.F << a.F, (b.F.array() + static_cast<int>(a.V.rows())).matrix();
  return m;
}

}  // namespace workspan::test
