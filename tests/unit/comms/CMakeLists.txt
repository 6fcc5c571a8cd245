formsim_add_gtest(test_comms SOURCES test_network.cpp DEPS formsim::comms LABELS unit)
