add_library(ehsteer_plant STATIC
  oil.cc pump.cc ehpv.cc hydrostatic_valve.cc cylinder.cc load.cc geometry.cc sensor.cc steering_plant.cc)
target_link_libraries(ehsteer_plant PUBLIC ehsteer_common)

ehsteer_add_tests(plant_tests
  SOURCES test/oil_test.cc test/ehpv_test.cc test/cylinder_test.cc test/hydrostatic_valve_test.cc
          test/load_test.cc test/sensor_test.cc test/pump_test.cc
          test/geometry_test.cc test/steering_plant_test.cc test/integration_study_test.cc
  LIBS ehsteer_plant)
