add_library(ehsteer_guidance STATIC
  path.cc path_file.cc chained_form.cc geometric_trackers.cc tracking_error.cc delay_compensated.cc)
# ehsteer_vehicle: LocalFrame (WGS84 -> ENU) for geodetic path files; its Geodetic is in the API.
target_link_libraries(ehsteer_guidance PUBLIC ehsteer_common ehsteer_vehicle
  PRIVATE nlohmann_json::nlohmann_json)

ehsteer_add_tests(guidance_tests
  SOURCES test/path_test.cc test/path_file_test.cc test/chained_form_test.cc
          test/geometric_trackers_test.cc test/tracking_error_test.cc test/no_alloc_test.cc
          test/delay_compensated_test.cc
  LIBS ehsteer_guidance ehsteer_counting_allocator)
