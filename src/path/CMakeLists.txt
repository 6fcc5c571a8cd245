# Module 'path': the curves a formation follows (circles, lines, arcs, smoothed waypoints), their parallels,
# projections, and the formation's reference motion along them. Pure geometry over core; docs/paths.md.
formsim_add_module(path
  SOURCES path.cpp waypoints.cpp reference.cpp
  PUBLIC_DEPS formsim::core)
