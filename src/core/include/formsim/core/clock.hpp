// Simulation time as an integer tick: t = tick * dt. No floating-point accumulation of time.
#pragma once
#include <cmath>
#include <cstdint>

namespace formsim {

using Tick = std::int64_t;

struct Clock {
  double dt = 1.0 / 240.0;  // physics step [s]
  // Time [s] at the start of `tick`.
  double TimeAt(Tick tick) const { return static_cast<double>(tick) * dt; }
  // Number of whole ticks in `seconds` [s], rounded to the nearest tick.
  Tick TicksIn(double seconds) const { return static_cast<Tick>(std::llround(seconds / dt)); }
};

}  // namespace formsim
