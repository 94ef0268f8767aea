add_library(ehsteer_sim STATIC target_profile.cc hil_simulation.cc field.cc fault_injection.cc)
target_link_libraries(ehsteer_sim PUBLIC ehsteer_ecu ehsteer_plant)

ehsteer_add_tests(sim_tests
  SOURCES test/hil_simulation_test.cc test/field_simulation_test.cc test/node_service_test.cc
  LIBS ehsteer_sim)

# Its own binary: it replaces the global operator new to count allocations.
ehsteer_add_tests(no_alloc_tests SOURCES test/no_alloc_test.cc LIBS ehsteer_sim ehsteer_counting_allocator)
