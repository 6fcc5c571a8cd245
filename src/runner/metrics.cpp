#include "formsim/runner/metrics.hpp"

#include <algorithm>
#include <cmath>

namespace formsim::runner {

SeriesStats Series::Stats(double window_s, double settle_tol, double since) const {
  SeriesStats st;
  if (t_.empty()) return st;
  const double t_end = t_.back();
  double sq = 0.0;
  int n = 0;
  for (std::size_t k = 0; k < t_.size(); ++k) {
    if (t_[k] < t_end - window_s - 1e-9 || t_[k] < since) continue;
    sq += e_[k] * e_[k];
    st.max_window = std::max(st.max_window, std::abs(e_[k]));
    ++n;
  }
  st.rms_window = n ? std::sqrt(sq / n) : 0.0;
  st.final_value = std::abs(e_.back());
  // Settled from the sample after the last one at or above the tolerance.
  std::size_t k = t_.size();
  while (k > 0 && std::abs(e_[k - 1]) < settle_tol) --k;
  if (k == 0) st.settle_time = t_.front();
  else if (k < t_.size() && t_end - t_[k] >= kMinSettledHoldS - 1e-9) st.settle_time = t_[k];
  return st;
}

const char* ToString(Verdict v) {
  switch (v) {
    case Verdict::kConverged: return "converged";
    case Verdict::kNotConverged: return "not_converged";
    case Verdict::kDiverging: return "diverging";
  }
  return "?";
}

double Series::MaxAbs() const {
  double m = 0.0;
  for (double e : e_) m = std::max(m, std::abs(e));
  return m;
}

Trend Series::TrendOver(double window_s, double since) const {
  Trend tr;
  if (t_.empty()) return tr;
  const double t_end = t_.back();
  double last = 0.0, prev = 0.0;
  int n_last = 0, n_prev = 0;
  for (std::size_t k = 0; k < t_.size(); ++k) {
    if (t_[k] < since) continue;
    if (t_[k] >= t_end - window_s - 1e-9) {
      last += std::abs(e_[k]);
      ++n_last;
    } else if (t_[k] >= t_end - 2.0 * window_s - 1e-9) {
      prev += std::abs(e_[k]);
      ++n_prev;
    }
  }
  tr.mean_abs_last = n_last ? last / n_last : 0.0;
  tr.has_prev = n_prev > 0;
  tr.mean_abs_prev = n_prev ? prev / n_prev : 0.0;
  return tr;
}

Verdict Series::Judge(double window_s, double tol, double since) const {
  if (t_.empty()) return Verdict::kNotConverged;
  if (Stats(window_s, tol, since).max_window < tol) return Verdict::kConverged;
  const Trend tr = TrendOver(window_s, since);
  if (tr.has_prev && tr.mean_abs_last > tol && tr.mean_abs_last - tr.mean_abs_prev > tol) return Verdict::kDiverging;
  return Verdict::kNotConverged;
}

double Series::Rms() const {
  double sq = 0.0;
  for (double e : e_) sq += e * e;
  return e_.empty() ? 0.0 : std::sqrt(sq / static_cast<double>(e_.size()));
}

}  // namespace formsim::runner

namespace formsim::runner {

double RunMetrics::SlipRms(std::size_t i) const {
  return slip_count[i] ? std::sqrt(slip_sum_sq[i] / static_cast<double>(slip_count[i])) : 0.0;
}

}  // namespace formsim::runner
