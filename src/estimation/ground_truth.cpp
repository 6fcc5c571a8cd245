#include "formsim/estimation/estimator.hpp"

namespace formsim::estimation {

GroundTruthEstimator::GroundTruthEstimator(Tick tick, const Pose2& initial) {
  estimate_.tick = tick;
  estimate_.pose = initial;
}

void GroundTruthEstimator::Predict(const OdometrySample&) { ++counters_.predictions; }

FixResult GroundTruthEstimator::Update(const PoseFix&) { return FixResult{FixOutcome::kIgnored, 0.0, 0}; }

void GroundTruthEstimator::ObserveTruth(Tick tick, const Pose2& truth) {
  estimate_.tick = tick;
  estimate_.pose = truth;
}

}  // namespace formsim::estimation
