// SPDX-License-Identifier: GPL-3.0-or-later
#include "cli/command.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <utility>
#include <vector>

#include "common/csv.h"
#include "common/error.h"
#include "common/output.h"

namespace workspan::cli {

namespace {
std::vector<std::pair<int, CommandSetup>>& registry() {
  static std::vector<std::pair<int, CommandSetup>> commands;
  return commands;
}
}  // namespace

CommandRegistration::CommandRegistration(int order, CommandSetup setup) {
  registry().emplace_back(order, setup);
}

std::function<void(const std::string&)> finite_number(const std::string& flag, double max,
                                                      bool zero_ok, double min) {
  return [flag, max, zero_ok, min](const std::string& value) {
    double v = 0.0;
    const char* begin = value.data();
    const char* end = begin + value.size();
    if (begin != end && *begin == '+') ++begin;
    const auto [ptr, ec] = std::from_chars(begin, end, v);
    if (ptr != end || (ec != std::errc() && ec != std::errc::result_out_of_range)) return;
    if (ec == std::errc() && std::isfinite(v) && v <= max &&
        ((v > 0.0 && v >= min) || (zero_ok && v == 0.0)))
      return;
    const std::string range = min > 0.0 ? "[" + format_double(min) + ", "
                              : zero_ok ? "[0, "
                                        : "(0, ";
    throw InputError(flag + " " + value + " is outside " + (min > 0.0 && zero_ok ? "0 and " : "") +
                     range + format_double(max) + "]; give a finite number in that range");
  };
}

void refuse_unused_flag(const CLI::Option* option, const std::string& flag, const std::string& used,
                        const std::string& chosen) {
  if (option->count() == 0) return;
  throw InputError(flag + " is only used with " + used + " (got " + chosen + "); leave it out");
}

void check_binary_output(bool binary, const std::string& out) {
  if (!binary) return;
  std::string ext = std::filesystem::path(out).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".ply") return;
  throw InputError("--binary is only used with a .ply output (got -o '" + out +
                   "', which is written as text); leave it out");
}

std::function<void(const std::string&)> output_extension(const std::string& flag,
                                                         const std::string& extension,
                                                         const std::string& format) {
  return [flag, extension, format](const std::string& value) {
    std::string ext = std::filesystem::path(value).extension().string();
    for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    if (ext == extension) return;
    throw InputError(flag + " '" + value + "': this command writes " + format +
                     " there; give the file the extension " + extension + " (e.g. '" +
                     std::filesystem::path(value).replace_extension(extension).string() + "')");
  };
}

void check_output_folder(const std::string& flag, const std::filesystem::path& dir) {
  namespace fs = std::filesystem;
  if (dir.empty()) throw InputError(flag + " is empty; name the folder to write into");
  std::error_code ec;
  const fs::file_status st = fs::status(dir, ec);
  if (fs::exists(st) && !fs::is_directory(st)) {
    throw InputError(flag + " '" + dir.string() + "' is a file, not a folder; name a folder");
  }
}

void create_output_folder(const std::string& flag, const std::filesystem::path& dir) {
  namespace fs = std::filesystem;
  check_output_folder(flag, dir);
  // The levels it makes are removed again, when empty, if the command fails (common/output.h).
  std::vector<fs::path> created;
  if (const std::string why = create_folders(dir, created); !why.empty()) {
    throw InputError("cannot create " + flag + " folder " + why);
  }
}

std::vector<CommandSetup> registered_commands() {
  auto sorted = registry();
  std::stable_sort(sorted.begin(), sorted.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<CommandSetup> out;
  for (const auto& [order, setup] : sorted) out.push_back(setup);
  return out;
}

}  // namespace workspan::cli
