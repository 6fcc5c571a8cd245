# Module 'comms': messages between robots in simulation time (latency, loss, range), per-robot mailboxes.
formsim_add_module(comms
  SOURCES network.cpp mailbox.cpp
  PUBLIC_DEPS formsim::core)
