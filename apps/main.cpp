// demfe: runs a scene (see apps/cli.h for the commands).
#include <iostream>

#include "apps/cli.h"

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  return demfe::apps::run_cli(args, std::cout, std::cerr);
}
