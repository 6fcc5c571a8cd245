# Module 'sim'. Here only the kinematic unicycle plant (no Bullet); the lead merges it into the Bullet sim module.
formsim_add_module(sim SOURCES unicycle_plant.cpp PUBLIC_DEPS formsim::core)
