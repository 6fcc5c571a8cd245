# study: sweep files, their expansion into runs, the sweep folder (expanded worlds, manifest, run states),
# the local process pool and the job files for GNU parallel and Slurm. Depends on scenario, not on runner:
# each run is a child `formsim run`.
formsim_add_module(study
  SOURCES sweep.cpp sweep_expect.cpp sweep_dir.cpp pool.cpp emit.cpp
  PUBLIC_DEPS formsim::core formsim::scenario
  PRIVATE_DEPS nlohmann_json::nlohmann_json yaml-cpp)
