// SPDX-License-Identifier: GPL-3.0-or-later
// workspan convert: copy a point file into another format, carrying the columns it can.
#include "cli/command.h"
#include "common/error.h"
#include "common/output.h"
#include "io/points.h"

namespace workspan::cli {
namespace {

struct ConvertOptions {
  std::string in;
  std::string out;
  bool binary = false;
};

void run_convert(const ConvertOptions& o) {
  check_binary_output(o.binary, o.out);
  OutputTransaction tx;  // stage first: a bad output path fails before any work
  if (!is_point_file(o.out)) {
    throw InputError("cannot write '" + o.out +
                     "': unknown point file extension; use .csv, .xyz, .ply or .pcd");
  }
  const auto out = tx.stage(o.out);
  const PointSet points = read_point_file(o.in);
  write_point_file(out, points, {.binary_ply = o.binary});
  tx.commit();
}

void add_convert(CLI::App& app) {
  auto opts = std::make_shared<ConvertOptions>();
  CLI::App* cmd = app.add_subcommand("convert", "copy a point file into another point format");
  cmd->add_option("--in", opts->in, kPointFileHelp)->required();
  cmd->add_option("-o,--out", opts->out,
                  "output point file, format from the extension: .csv (t first, then x,y,z and "
                  "the other columns), .xyz (positions only), .ply, .pcd (x,y,z and the other "
                  "columns, as doubles)")
      ->required();
  cmd->add_flag("--binary", opts->binary, "write .ply as binary_little_endian (default ascii)");
  cmd->callback([opts] { run_convert(*opts); });
}

const CommandRegistration convert_registration{900, &add_convert};

}  // namespace
}  // namespace workspan::cli
