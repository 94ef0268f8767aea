# Scenario files on their own, so the fuzz harness (fuzz/scenario_fuzz.cc) links them without
# the runner, plots and report.
add_library(ehsteer_scenario STATIC scenario.cc)
target_link_libraries(ehsteer_scenario PUBLIC ehsteer_sim PRIVATE PkgConfig::TOMLPP)

add_library(ehsteer_experiments STATIC
  metrics.cc plot.cc report.cc identify.cc runner.cc reproduce.cc)
target_link_libraries(ehsteer_experiments PUBLIC ehsteer_scenario ehsteer_sim
                      nlohmann_json::nlohmann_json PRIVATE PkgConfig::TOMLPP)

ehsteer_add_tests(experiments_tests
  SOURCES test/metrics_test.cc test/plot_test.cc test/report_test.cc test/scenario_test.cc
          test/calibration_test.cc test/field_scenario_test.cc
  LIBS ehsteer_experiments)
