// SPDX-License-Identifier: GPL-3.0-or-later
// Temporal down-sampling of a demonstration to m samples (paper eq. 8).
#pragma once

#include "preprocess/report.h"

namespace workspan {

/// Keep m samples of a recording of n, evenly spaced in sample index: sample j (j = 0..m-1)
/// is round(j (n-1) / (m-1)), so the first and last samples are always kept and the order is
/// kept. The paper records at a fixed rate (1 kHz), where even in index is even in time; it
/// leaves the spacing open (eq. 8 only names S = {xi_j}, j = 1..m). Spacing by index rather
/// than by the t column keeps the result independent of clock jitter and of gaps in t.
/// m >= n keeps every sample; m = 1 keeps the first. Throws InputError when m < 1.
/// @param[in] n  number of samples in the recording
/// @param[in] m  number of samples to keep
FilterResult temporal_downsample(Eigen::Index n, Eigen::Index m);

}  // namespace workspan
