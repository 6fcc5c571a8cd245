// Metrics of a run (summary.json): formation and tracking errors over the run's recorded samples.
#pragma once
#include <array>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace formsim::runner {

// Errors below this count as settled [m] (formation error |s_ij - s^R_ij|).
inline constexpr double kSettleToleranceM = 0.01;
// Window at the end of a run over which RMS and max are taken [s].
inline constexpr double kFinalWindowS = 10.0;

struct SeriesStats {
  double final_value = 0.0;   // |e| at the last sample
  double rms_window = 0.0;    // RMS of e over the final window
  double max_window = 0.0;    // max |e| over the final window
  std::optional<double> settle_time;  // first t after which |e| < tolerance for good; none if it never settles
};

// A settled stretch must last at least this long: settling seen only in the last samples is not settling [s].
inline constexpr double kMinSettledHoldS = 1.0;
// The run's verdict on one error series (and, the worst over its edges, on the run).
enum class Verdict { kConverged, kNotConverged, kDiverging };
const char* ToString(Verdict v);

struct Trend {
  double mean_abs_last = 0.0;  // mean |e| over the final window
  double mean_abs_prev = 0.0;  // mean |e| over the window before it (0 when the run is shorter)
  bool has_prev = false;
};

// Accumulates a scalar series (t, e) and summarizes it.
// `since` [s] (worlds with events: the start of the run's last phase): samples before it are not part of the
// final window (-inf: the plain last window_s of the series).
class Series {
 public:
  void Add(double t, double e) { t_.push_back(t), e_.push_back(e); }
  SeriesStats Stats(double window_s, double settle_tol, double since = -kInf) const;
  bool empty() const { return t_.empty(); }
  double Rms() const;  // over the whole series
  double MaxAbs() const;  // over the whole series
  Trend TrendOver(double window_s, double since = -kInf) const;
  const std::vector<double>& times() const { return t_; }
  const std::vector<double>& values() const { return e_; }
  // converged: max |e| over the final window below `tol`; diverging: the mean |e| over the final window is
  // above `tol` and exceeds the mean over the window before by more than `tol` (the error grows by more
  // than the tolerance per window: a drift, not a slow convergence or a steady oscillation); otherwise
  // not converged.
  Verdict Judge(double window_s, double tol, double since = -kInf) const;

 private:
  static constexpr double kInf = std::numeric_limits<double>::infinity();
  std::vector<double> t_, e_;
};

// What a run accumulates on its record ticks for summary.json.
struct RunMetrics {
  std::vector<Series> edges;                   // formation error s_ij - s^R_ij per edge id [m], while in force
  Series formation_error;                      // the largest |edge error| over the edges in force [m] (recovery)
  std::vector<std::array<Series, 3>> tracking; // per robot: x_e [m], y_e [m], alpha_e [rad] (ground truth)
  std::vector<Series> estimation;              // per robot: |belief - truth| position error [m]
  std::vector<double> slip_max_abs, slip_sum_sq;  // per robot, drive wheels after the first second
  std::vector<long long> slip_count;
  double SlipRms(std::size_t i) const;
};

}  // namespace formsim::runner
