// Analyses that compare finished runs (read from their run directories).
#pragma once

#include <string>
#include <vector>

namespace demfe::coupling {

// Loading-branch equilibrium points of an oedometer run: the rows of RUN_DIR/stages.csv whose
// target stress rises above all before it. Throws std::runtime_error naming the file and what
// is missing.
struct StageLine {
  std::vector<double> sigma;  // sigma_v [Pa]
  std::vector<double> e;      // voids ratio [-]
};
StageLine read_loading_stages(const std::string& run_dir);

// Liu–Carter destructuring of a cemented run against an uncemented one (dem::fit_destructuring,
// the yield stress from dem::analyse_compression of the cemented line). Writes
// CEMENTED_DIR/destructuring.json and returns a one-paragraph summary.
std::string write_destructuring(const std::string& cemented_dir, const std::string& uncemented_dir);

}  // namespace demfe::coupling
