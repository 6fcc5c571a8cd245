# Every dependency comes from a Debian 12 package (see .ci/run for the list).
find_package(PkgConfig REQUIRED)

# Debian's BulletConfig.cmake is broken (relative paths, no targets): use pkg-config.
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet)
# urdfdom ships no version file, so no version is requested.
find_package(urdfdom REQUIRED)
find_package(assimp REQUIRED)  # mesh files (STL, COLLADA, ...) for collision hulls and footprints
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(spdlog REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
find_package(TBB REQUIRED)  # oneTBB (libtbb-dev): the physics shards and the per-robot stages (runner::Parallel)

if(FORMSIM_WITH_RENDER)
  # OSMesa exports the GL entry points itself; never link libGL as well (glGetString then returns NULL).
  pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
  find_package(PNG REQUIRED)
  find_package(Freetype REQUIRED)
endif()
if(FORMSIM_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(FORMSIM_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()
