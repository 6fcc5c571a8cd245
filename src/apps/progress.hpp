// Progress of a long job (a render, a long simulation run): a bar with rate and ETA redrawn in place
// when stderr is a terminal, plain log lines (every 10 % or 10 s) otherwise.
#pragma once
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>

namespace formsim::apps {

class Progress {
 public:
  enum class Mode { kAuto, kBar, kLines, kQuiet };
  // `label` names the job ("render"), `total` the number of units ("frames", "steps"); total <= 0
  // means unknown (no percentage, no ETA).
  Progress(std::string label, std::int64_t total, std::string unit, Mode mode = Mode::kAuto,
           std::FILE* out = stderr);
  ~Progress();  // calls Finish() if it was not called
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  // `done` units are finished (monotonic). Cheap: redraws at most every 100 ms.
  void Update(std::int64_t done);
  // Prints the final line (units, elapsed time, rate).
  void Finish();

 private:
  using Clock = std::chrono::steady_clock;
  void Print(bool final);
  std::string label_;
  std::int64_t total_;
  std::string unit_;
  Mode mode_;
  std::FILE* out_;
  Clock::time_point start_, last_draw_;
  std::int64_t done_ = 0;
  int last_decile_ = 0;
  bool finished_ = false;
};

// "1:05" / "12 s" style duration of `seconds`.
std::string FormatDuration(double seconds);

}  // namespace formsim::apps
