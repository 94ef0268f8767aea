add_library(ehsteer_control STATIC steering_controller.cc eps_controller.cc direction_detector.cc
  smith_controller.cc steering_law.cc)
target_link_libraries(ehsteer_control PUBLIC ehsteer_common)

ehsteer_add_tests(control_tests
  SOURCES test/steering_controller_test.cc test/eps_controller_test.cc test/smith_controller_test.cc
          test/direction_detector_test.cc
  LIBS ehsteer_control)
