// A formation world's geometry for a run, derived once from the scenario: each robot's path (the parallel of
// the base path at its offset; the paper's concentric circles exactly as given), where the robots start on
// it, their places in the formation, and how the formation's reference moves along the base path - where it
// starts, how fast, and where it comes to rest on an open path (docs/paths.md).
#pragma once
#include <vector>

#include "formsim/path/path.hpp"
#include "formsim/path/reference.hpp"
#include "formsim/scenario/scenario.hpp"

namespace formsim::runner {

struct FormationGeometry {
  std::vector<path::ParallelPath> paths;  // per robot (N)
  std::vector<double> start_sigma;        // the progress of each robot's start on the base path [m] (N)
  // Each robot's place relative to the formation's front: potentials of the separations, o_i - o_j = s^R_ij, the
  // largest 0 in each connected part of the graph [m] (N).
  std::vector<double> place;
  // The front place's progress at t = 0: the mean of start_sigma - place [m]; the reference starts there.
  double front_sigma0 = 0.0;
  path::ReferenceMotion reference;  // along the base path from t = 0 (stops with the front place at an open path's end)
  // virtual_vehicle: trajectory - each robot's virtual vehicle's progress at t = 0 [m] (N): reference_along,
  // the paper's phase on a circle, or its formation place.
  std::vector<double> reference_sigma0;
};

// The geometry of `sc`'s formation (sc.formation.enabled and its base path built: a validated scenario).
FormationGeometry MakeFormationGeometry(const scenario::Scenario& sc);

}  // namespace formsim::runner
