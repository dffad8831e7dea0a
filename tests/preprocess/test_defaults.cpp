// SPDX-License-Identifier: GPL-3.0-or-later
// The filters' defaults on simulated demonstrations with 1 % injected spikes (issue 5): the
// statistical filter removes >= 95 % of the spikes and keeps >= 98 % of the inliers; so does
// the radius filter.
#include <catch2/catch.hpp>

#include "demo/simulate.h"
#include "preprocess/outliers.h"
#include "preprocess/report.h"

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
    const workspan::OutlierScore sor =
        workspan::score_outliers(workspan::statistical_outlier_removal(d.positions), d.outlier);
    const workspan::OutlierScore ror =
        workspan::score_outliers(workspan::radius_outlier_removal(d.positions), d.outlier);
    INFO(scenario << ": statistical removed " << sor.removed << " kept " << sor.kept
                  << "; radius removed " << ror.removed << " kept " << ror.kept);
    CHECK(sor.removed >= 0.95);
    CHECK(sor.kept >= 0.98);
    CHECK(ror.removed >= 0.95);
    CHECK(ror.kept >= 0.98);
  }
}
