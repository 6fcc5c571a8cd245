// The reference schedule a robot's local model is linearized about (reference.hpp).
#include "formsim/control/reference.hpp"

#include <cmath>

namespace formsim::control {
namespace {

// The paper's circles given by a yaw rate: the reference speeds and gains exactly as it writes them.
bool PaperCircle(const path::ParallelPath& p, const path::ReferenceMotion& ref) {
  return ref.yaw_rate != 0.0 && p.base().kind() == path::Kind::kCircle;
}

// Over [t0, t0 + T] the reference moves at its constant cruise speed (or rests for good).
enum class Phase { kCruise, kRest, kVarying };
Phase PhaseOver(const path::ReferenceMotion& ref, double t0, double T) {
  if (!(t0 + T > ref.BrakeTime())) return Phase::kCruise;
  if (t0 >= ref.StopTime()) return Phase::kRest;
  return Phase::kVarying;
}

}  // namespace

void ReferenceSchedule(const path::ParallelPath& path, const path::ReferenceMotion& ref, double sigma, double t,
                       double T, std::span<StepReference> out) {
  if (PaperCircle(path, ref)) {
    const StepReference r{std::abs(ref.yaw_rate) * path.circle_radius(), ref.yaw_rate};
    for (StepReference& o : out) o = r;
    return;
  }
  const path::Path& base = path.base();
  const double d = path.offset();
  const double at_t = ref.DistanceAt(t);
  for (std::size_t k = 0; k < out.size(); ++k) {
    const double t0 = t + static_cast<double>(k) * T;
    const double s0 = sigma + (ref.DistanceAt(t0) - at_t), s1 = sigma + (ref.DistanceAt(t0 + T) - at_t);
    const Phase phase = PhaseOver(ref, t0, T);
    double curv = 0.0;
    if (phase == Phase::kRest) {
      out[k] = {0.0, 0.0};
    } else if (phase == Phase::kCruise && base.ConstantCurvatureOver(s0, s1, &curv)) {
      out[k] = {ref.speed * (1.0 - curv * d), curv * ref.speed};  // exactly the same numbers along the stretch
    } else {
      out[k] = {(path.Arc(s1) - path.Arc(s0)) / T, (base.HeadingAt(s1) - base.HeadingAt(s0)) / T};
    }
  }
}

ProgressGains Gains(const path::ParallelPath& path, const path::ReferenceMotion& ref, double sigma, double t, double T) {
  if (PaperCircle(path, ref)) {
    const double R = path.base().radius();
    return {R / path.circle_radius(), path.base().clockwise() ? -R : R};
  }
  const path::Path& base = path.base();
  const double d = path.offset();
  const double s1 = sigma + (ref.DistanceAt(t + T) - ref.DistanceAt(t));
  double curv = 0.0;
  if (s1 == sigma || (PhaseOver(ref, t, T) == Phase::kCruise && base.ConstantCurvatureOver(sigma, s1, &curv))) {
    if (s1 == sigma) curv = base.CurvatureAt(sigma);
    return {1.0 / (1.0 - curv * d), curv != 0.0 ? 1.0 / curv : 0.0};
  }
  const double ds = s1 - sigma, dturn = base.HeadingAt(s1) - base.HeadingAt(sigma);
  return {ds / (path.Arc(s1) - path.Arc(sigma)), dturn != 0.0 ? ds / dturn : 0.0};
}

}  // namespace formsim::control
