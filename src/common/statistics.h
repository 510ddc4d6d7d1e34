#pragma once
// Summaries of a list of measurements (errors, timings).
#include <vector>

namespace focustune {

// Element n/2 of the sorted values, as ACE's evaluation takes its medians; 0 for none.
double median(std::vector<double> values);

}  // namespace focustune
