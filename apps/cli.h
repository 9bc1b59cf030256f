// The demfe command line (kept apart from main() so tests can call it in-process):
//   demfe run SCENE.prm [--output DIR] [--set "Section/Sub/name=value" ...]
//   demfe check SCENE.prm [--set ...]
//   demfe --print-parameters
// Exit codes: 0 success, 1 run failure, 2 bad input (file, parameter, combination), 130 interrupted.
#pragma once

#include <ostream>
#include <string>
#include <vector>

namespace demfe::apps {

int run_cli(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace demfe::apps
