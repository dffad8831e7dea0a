// SPDX-License-Identifier: GPL-3.0-or-later
#include "preprocess/report.h"

#include "common/format.h"

namespace workspan {

std::string FilterReport::summary() const {
  const std::string percent = format_fixed(
      input_count > 0 ? 100.0 * static_cast<double>(removed()) / static_cast<double>(input_count)
                      : 0.0,
      2);
  std::string s = step + " (" + parameters + "): removed " + std::to_string(removed()) + " of " +
                  std::to_string(input_count) + " points (" + percent + " %), kept " +
                  std::to_string(kept_count);
  if (!note.empty()) s += "; " + note;
  return s;
}

OutlierScore score_outliers(const FilterResult& result, const std::vector<bool>& outlier) {
  std::vector<char> kept(outlier.size(), 0);
  for (const Eigen::Index k : result.kept) kept[static_cast<std::size_t>(k)] = 1;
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
  OutlierScore score;
  if (outliers > 0) score.removed = removed / outliers;
  if (inliers > 0) score.kept = kept_inliers / inliers;
  return score;
}

}  // namespace workspan
