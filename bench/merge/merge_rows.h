// The merge half of bench suite `merge`: the views written once (merge_views.h), every method of
// merge_methods.h run in a process of its own on them, and one row per method and measure.
#pragma once

#include "bench/report.h"

namespace gridscan::bench {

// `self` is the bench binary, started again with `hidden_flag METHOD DIR OUT` per method.
void addMergeRows(Report& report, const char* self, const char* hidden_flag);

}  // namespace gridscan::bench
