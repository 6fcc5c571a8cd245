formsim_add_gtest(test_sim_model SOURCES test_urdf_loader.cpp DEPS formsim::sim LABELS unit)
