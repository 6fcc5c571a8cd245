formsim_add_module(sim
  SOURCES urdf_loader.cpp physics_world.cpp diff_drive.cpp unicycle_plant.cpp sensors.cpp health.cpp shard_layout.cpp
  PUBLIC_DEPS formsim::core formsim::geom Eigen3::Eigen
  PRIVATE_DEPS PkgConfig::BULLET urdfdom::urdfdom_model assimp::assimp TBB::tbb)
