// SPDX-License-Identifier: GPL-3.0-or-later
// Fuzz target: the filter-spec parser (parse_filter_spec, preprocess/pipeline.h), then the
// parsed steps run on a small fixed cloud (run_filters), so a parameter the parser lets
// through but a filter cannot take is found too.
#include <Eigen/Core>
#include <string>

#include "fuzz_common.h"
#include "preprocess/pipeline.h"

namespace {
/// 200 points on a coarse grid with a few far outliers.
const Eigen::MatrixX3d& cloud() {
  static const Eigen::MatrixX3d P = [] {
    Eigen::MatrixX3d p(200, 3);
    for (Eigen::Index i = 0; i < p.rows(); ++i)
      p.row(i) << 0.01 * double(i % 7), 0.01 * double((i / 7) % 6), 0.01 * double(i / 42);
    p.row(17) << 1, 1, 1;
    p.row(99) << -2, 0, 0.5;
    return p;
  }();
  return P;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string spec(reinterpret_cast<const char*>(data), size);
  return workspan::fuzz::expect_input_errors([&] {
    const workspan::FilterPipeline pipeline = workspan::parse_filter_spec(spec);
    (void)workspan::run_filters(cloud(), pipeline);
  });
}
