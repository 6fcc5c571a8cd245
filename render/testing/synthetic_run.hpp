// A scripted formation on circles, as a run directory would hold it: for tests, benchmarks and docs
// until the simulator writes real ones. Robots converge to their circles and to the desired arc
// separations; estimates wobble around the truth; Nash iterations fall as the formation settles.
#pragma once
#include <string>

#include "formsim/render/run_data.hpp"

namespace formsim::render::testing {

struct SyntheticRunOptions {
  int robots = 3;              // 3: the paper's three robots on R = 1, 1.5, 2 m; more: rings of robots
  double duration_s = 45.0;    // [s]
  double dt_s = 1.0 / 240.0;   // physics step [s]
  int record_every = 1;        // a trace row every this many ticks
  bool estimates = true;       // est_* columns filled
  bool nash = true;            // nash_iter filled
};

// The scene and samples of a synthetic run, in memory.
RunData MakeSyntheticRun(const SyntheticRunOptions& options);

// Writes run.json, scene.json, trace.csv and formation.csv (17 significant digits) into `dir`
// (created), as the runner does. `format_version` and `status` go into run.json.
void WriteRunDirectory(const RunData& run, const std::string& dir, int format_version = kRunFormatVersion,
                       const std::string& status = "complete");

}  // namespace formsim::render::testing
