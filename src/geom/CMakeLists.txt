# Module 'geom': the static parts of a world in the ground plane (obstacles as body definitions with their
# shapes, robots' footprints) and the distances between convex regions. Plain data over core: the scenario
# parses obstacles into it, sim builds Bullet bodies from it, control reads it from the task, the runner
# measures clearances with it. docs/safety.md.
formsim_add_module(geom
  SOURCES convex.cpp obstacle.cpp nearest.cpp
  PUBLIC_DEPS formsim::core)
