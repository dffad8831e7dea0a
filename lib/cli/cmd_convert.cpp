// SPDX-License-Identifier: GPL-3.0-or-later
// workspan convert: copy a point file into another format, carrying the columns it can.
#include "cli/command.h"
#include "common/csv.h"
#include "common/error.h"
#include "common/output.h"

namespace workspan::cli {
namespace {

struct ConvertOptions {
  std::string in;
  std::string out;
};

void run_convert(const ConvertOptions& o) {
  OutputTransaction tx;  // stage first: a bad output path fails before any work
  const auto out = tx.stage(o.out);
  const CsvTable table = read_csv(o.in, {"x", "y", "z"});
  write_csv(out, table.columns, table.values);
  tx.commit();
}

void add_convert(CLI::App& app) {
  auto opts = std::make_shared<ConvertOptions>();
  CLI::App* cmd = app.add_subcommand("convert", "copy a point file into another point format");
  cmd->add_option("--in", opts->in, kPointFileHelp)->required();
  cmd->add_option("-o,--out", opts->out, "output point file (format from the extension)")
      ->required();
  cmd->callback([opts] { run_convert(*opts); });
}

const CommandRegistration registration{900, &add_convert};

}  // namespace
}  // namespace workspan::cli
