add_library(ehsteer_ecu STATIC steering_ecu.cc pved_node.cc eps_node.cc realtime_loop.cc
  gnss_node.cc path_tracker_node.cc)
target_link_libraries(ehsteer_ecu PUBLIC ehsteer_control ehsteer_can ehsteer_vehicle ehsteer_guidance)

ehsteer_add_tests(ecu_tests
  SOURCES test/steering_ecu_test.cc test/pved_node_test.cc test/network_test.cc test/realtime_loop_test.cc
    test/gnss_node_test.cc test/path_tracker_node_test.cc test/node_names_test.cc test/eps_node_test.cc
  LIBS ehsteer_ecu)
