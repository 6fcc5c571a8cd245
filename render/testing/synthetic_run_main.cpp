// formsim_synthetic_run DIR [ROBOTS] [DURATION_S] [RECORD_EVERY]: writes a synthetic run directory.
#include <cstdio>
#include <cstdlib>
#include <exception>

#include "synthetic_run.hpp"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s DIR [ROBOTS=3] [DURATION_S=45] [RECORD_EVERY=1]\n", argv[0]);
    return 2;
  }
  formsim::render::testing::SyntheticRunOptions o;
  if (argc > 2) o.robots = std::atoi(argv[2]);
  if (argc > 3) o.duration_s = std::atof(argv[3]);
  if (argc > 4) o.record_every = std::atoi(argv[4]);
  try {
    formsim::render::testing::WriteRunDirectory(formsim::render::testing::MakeSyntheticRun(o), argv[1]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
  return 0;
}
