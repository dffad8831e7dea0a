// SPDX-License-Identifier: GPL-3.0-or-later
// Heap allocations made between two calls, counted in the workspan executable (every malloc of
// the project's code and every operator new): `workspan replay` checks its loop with them.
#pragma once

namespace workspan::cli {

/// Count from now on (from 0).
void start_counting_allocations();
/// Stop, and return how many allocations were made since start_counting_allocations().
long long stop_counting_allocations();

}  // namespace workspan::cli
