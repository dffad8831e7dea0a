// SPDX-License-Identifier: GPL-3.0-or-later
// The filters' defaults on simulated demonstrations with 1 % injected spikes (issue 5): the
// statistical filter removes >= 95 % of the spikes and keeps >= 98 % of the inliers; so does
// the radius filter.
#include <catch2/catch.hpp>

#include "demo/simulate.h"
#include "preprocess/outliers.h"

namespace {

struct Score {
  double removed = 0.0;  ///< fraction of the labelled outliers removed
  double kept = 0.0;     ///< fraction of the inliers kept
};

Score score(const workspan::FilterResult& r, const std::vector<bool>& outlier) {
  std::vector<char> kept(outlier.size(), 0);
  for (const Eigen::Index k : r.kept) kept[static_cast<std::size_t>(k)] = 1;
  double outliers = 0, removed = 0, inliers = 0, kept_inliers = 0;
  for (std::size_t i = 0; i < outlier.size(); ++i) {
    if (outlier[i]) {
      ++outliers;
      removed += !kept[i];
    } else {
      ++inliers;
      kept_inliers += kept[i];
    }
  }
  return {removed / outliers, kept_inliers / inliers};
}

}  // namespace

TEST_CASE(
    "filter defaults: with 1 % spikes the statistical and radius filters remove >= 95 % "
    "of them and keep >= 98 % of the inliers",
    "[preprocess]") {
  // Seed 3 was not among the seeds the defaults were chosen on (1 and 2).
  for (const char* scenario : {"container", "mug", "pot", "wrist", "shoulder", "hypertonic"}) {
    workspan::demo::SimulationOptions o;
    o.scenario = scenario;
    o.seed = 3;
    o.outliers = 0.01;
    const workspan::demo::Demonstration d = workspan::demo::simulate(o);
    REQUIRE(d.positions.rows() == 45000);
    const Score sor = score(workspan::statistical_outlier_removal(d.positions), d.outlier);
    const Score ror = score(workspan::radius_outlier_removal(d.positions), d.outlier);
    INFO(scenario << ": statistical removed " << sor.removed << " kept " << sor.kept
                  << "; radius removed " << ror.removed << " kept " << ror.kept);
    CHECK(sor.removed >= 0.95);
    CHECK(sor.kept >= 0.98);
    CHECK(ror.removed >= 0.95);
    CHECK(ror.kept >= 0.98);
  }
}
