# libFuzzer harnesses (fuzz/README.md). Each harness <name> is fuzz/<name>_fuzz.cc, seeded from
# fuzz/corpus/<name>/; ctest runs each for EHSTEER_FUZZ_SECONDS (fuzz/short_run.sh), and
# tools/fuzz.sh runs them for long.
set(EHSTEER_FUZZ_SECONDS 3 CACHE STRING "Seconds of each harness's short run under ctest")

# harness -> library it exercises
set(harness_libs
  frame_decoders=ehsteer_can
  frame_round_trip=ehsteer_can
  cannelloni=ehsteer_can
  candump=ehsteer_can
  pcap=ehsteer_can
  scenario=ehsteer_experiments
  path_csv=ehsteer_guidance
  path_geojson=ehsteer_guidance
  steering_ecu=ehsteer_ecu)

foreach(entry ${harness_libs})
  string(REPLACE "=" ";" pair ${entry})
  list(GET pair 0 name)
  list(GET pair 1 lib)
  set(test_name fuzz_${name})
  if(EHSTEER_FUZZ_SKIP_REASON)
    add_test(NAME ${test_name}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/short_run.sh --skip "${EHSTEER_FUZZ_SKIP_REASON}")
  else()
    add_executable(${name}_fuzz ${name}_fuzz.cc)
    target_link_libraries(${name}_fuzz PRIVATE ${lib})
    target_include_directories(${name}_fuzz PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_options(${name}_fuzz PRIVATE -fsanitize=fuzzer)
    add_test(NAME ${test_name}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/short_run.sh $<TARGET_FILE:${name}_fuzz>
                     ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name} ${EHSTEER_FUZZ_SECONDS}
                     ${CMAKE_CURRENT_BINARY_DIR}/short/${name})
    set_tests_properties(${test_name} PROPERTIES TIMEOUT 120)
  endif()
  set_tests_properties(${test_name} PROPERTIES SKIP_RETURN_CODE 77 LABELS fuzz)
endforeach()
