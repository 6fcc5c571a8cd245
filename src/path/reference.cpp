// The formation's reference motion along its base path (reference.hpp).
#include "formsim/path/reference.hpp"

#include <algorithm>
#include <cmath>

namespace formsim::path {

double ReferenceMotion::Braking() const {
  if (!std::isfinite(stop_distance) || speed <= 0.0) return deceleration;
  const double need = speed * speed / (2.0 * deceleration);  // braking distance at `deceleration`
  return stop_distance >= need ? deceleration : speed * speed / (2.0 * std::max(stop_distance, 1e-300));
}

double ReferenceMotion::BrakeTime() const {
  if (!std::isfinite(stop_distance)) return std::numeric_limits<double>::infinity();
  if (speed <= 0.0) return 0.0;
  const double a = Braking();
  return std::max(0.0, (stop_distance - speed * speed / (2.0 * a)) / speed);
}

double ReferenceMotion::StopTime() const {
  if (!std::isfinite(stop_distance)) return std::numeric_limits<double>::infinity();
  if (speed <= 0.0) return 0.0;
  return BrakeTime() + speed / Braking();
}

double ReferenceMotion::SpeedAt(double t) const {
  const double t1 = BrakeTime();
  if (!(t > t1)) return speed;  // also while never braking (t1 = +inf)
  return std::max(0.0, speed - Braking() * (t - t1));
}

double ReferenceMotion::DistanceAt(double t) const {
  const double t1 = BrakeTime();
  if (!(t > t1)) return speed * t;
  const double a = Braking();
  const double tau = std::min(t - t1, speed / a);
  return std::min(stop_distance, speed * t1 + speed * tau - 0.5 * a * tau * tau);
}

}  // namespace formsim::path
