// heatmpc serve: the REST server. Until the service exists it says so plainly instead of
// pretending to run.
#include <cstdio>
#include <cstring>

#include "server/commands.h"

namespace heatmpc::cli {

int RunServe(int argc, char** argv, int first) {
  for (int i = first; i < argc; ++i) {
    if (std::strcmp(argv[i], "--help") == 0) {
      std::printf(
          "usage: heatmpc serve [--listen 127.0.0.1:8080] [--data-dir DIR] [--house FILE ...]\n"
          "Runs the REST server (API.md). Not available in this build yet.\n");
      return 0;
    }
  }
  std::fprintf(stderr,
               "heatmpc serve: the REST server is not part of this build yet; the models, "
               "estimators and benchmarks are (try 'heatmpc bench ekf').\n");
  return 1;
}

}  // namespace heatmpc::cli
