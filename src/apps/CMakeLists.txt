add_executable(ehsteer main.cc bench_command.cc sweep_command.cc)
target_link_libraries(ehsteer PRIVATE ehsteer_experiments CLI11::CLI11)
target_include_directories(ehsteer PRIVATE ${PROJECT_SOURCE_DIR}/src)

add_test(NAME cli_tests
  COMMAND ${CMAKE_COMMAND} -E env EHSTEER=$<TARGET_FILE:ehsteer>
          bash ${CMAKE_CURRENT_SOURCE_DIR}/test/cli_test.sh
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})

# Bad input as an attacker gives it: clear errors, no crash, hang or escape from --out.
add_test(NAME bad_input_tests
  COMMAND ${CMAKE_COMMAND} -E env EHSTEER=$<TARGET_FILE:ehsteer>
          bash ${CMAKE_CURRENT_SOURCE_DIR}/test/bad_input_test.sh
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})

# `ehsteer can decode|replay` and `run --can-log/--pcap` (can_commands.h).
target_sources(ehsteer PRIVATE can_commands.cc)
add_test(NAME can_cli_tests
  COMMAND ${CMAKE_COMMAND} -E env EHSTEER=$<TARGET_FILE:ehsteer>
          bash ${CMAKE_CURRENT_SOURCE_DIR}/test/can_cli_test.sh
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})

# `ehsteer ecu` and `ehsteer plant`: real-time processes on real transports (process_commands.h).
target_sources(ehsteer PRIVATE process_commands.cc)
# Under the sanitizers the processes run several times slower, so the timing-accuracy check
# (RMS within 10 % of the in-process run) is reported there but asserted only in plain builds.
if(EHSTEER_SANITIZE)
  set(EHSTEER_SANITIZED 1)
else()
  set(EHSTEER_SANITIZED 0)
endif()
add_test(NAME two_process_tests
  COMMAND ${CMAKE_COMMAND} -E env EHSTEER=$<TARGET_FILE:ehsteer> EHSTEER_SANITIZED=${EHSTEER_SANITIZED}
          bash ${CMAKE_CURRENT_SOURCE_DIR}/test/two_process_test.sh
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(two_process_tests PROPERTIES RUN_SERIAL TRUE TIMEOUT 300)

# Field tests through the CLI: example path files, tracking metrics, GNSS/INS frames on can1.
add_test(NAME field_cli_tests
  COMMAND ${CMAKE_COMMAND} -E env EHSTEER=$<TARGET_FILE:ehsteer>
          bash ${CMAKE_CURRENT_SOURCE_DIR}/test/field_cli_test.sh
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})

# `ehsteer tracker` with `ehsteer ecu` and `ehsteer plant --no-tracker`: a field run as three
# real-time processes.
add_test(NAME field_process_tests
  COMMAND ${CMAKE_COMMAND} -E env EHSTEER=$<TARGET_FILE:ehsteer>
          bash ${CMAKE_CURRENT_SOURCE_DIR}/test/field_process_test.sh
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(field_process_tests PROPERTIES RUN_SERIAL TRUE TIMEOUT 120)

# Golden trajectories (docs/golden.md): the one command that rewrites them on purpose, after a
# change of the model; review and commit the diff of src/experiments/test/golden/.
add_custom_target(golden-regenerate
  COMMAND ehsteer golden --regenerate --source-dir ${PROJECT_SOURCE_DIR}
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
  DEPENDS ehsteer
  USES_TERMINAL
  COMMENT "Regenerating the golden trajectories in src/experiments/test/golden")
# `ehsteer vt` and `ehsteer live`: the operator's virtual terminal (vt_commands.h, docs/vt.md).
target_sources(ehsteer PRIVATE vt_commands.cc)
target_link_libraries(ehsteer PRIVATE ehsteer_vt)
# The VT in a real browser: Debian's Chromium driven by playwright-core (web/test, installed by
# tools/install-deps.sh), `ehsteer live` and `ehsteer ecu` + `plant` + `vt`. Exit 77 = skipped
# (printed reason: Chromium cannot start). Screenshots of each tab go to build/vt-screens.
find_program(EHSTEER_NODE node)
if(EHSTEER_NODE)
  add_test(NAME vt_browser_tests
    COMMAND ${CMAKE_COMMAND} -E env EHSTEER=$<TARGET_FILE:ehsteer> SHOT_DIR=${CMAKE_BINARY_DIR}/vt-screens
            ${EHSTEER_NODE} ${PROJECT_SOURCE_DIR}/web/test/vt_browser_test.js
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(vt_browser_tests PROPERTIES SKIP_RETURN_CODE 77 RUN_SERIAL TRUE TIMEOUT 150)
else()
  message(WARNING "node not found: the VT browser test is not registered (tools/install-deps.sh installs it)")
endif()
add_test(NAME vt_cli_tests
  COMMAND ${CMAKE_COMMAND} -E env EHSTEER=$<TARGET_FILE:ehsteer>
          bash ${CMAKE_CURRENT_SOURCE_DIR}/test/vt_cli_test.sh
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
# `ehsteer faults` (the fault matrix) and the processes' reports of bad datagrams / rejected frames.
add_test(NAME faults_cli_tests
  COMMAND ${CMAKE_COMMAND} -E env EHSTEER=$<TARGET_FILE:ehsteer>
          bash ${CMAKE_CURRENT_SOURCE_DIR}/test/faults_cli_test.sh
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
# `ehsteer calibrate` (calibrate_command.h, docs/calibrate.md): end to end against `ehsteer plant`
# over the UDP bus, identified values checked against the twin's own parameters.
target_sources(ehsteer PRIVATE calibrate_command.cc)
add_test(NAME calibrate_cli_tests
  COMMAND ${CMAKE_COMMAND} -E env EHSTEER=$<TARGET_FILE:ehsteer>
          bash ${CMAKE_CURRENT_SOURCE_DIR}/test/calibrate_cli_test.sh
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(calibrate_cli_tests PROPERTIES RUN_SERIAL TRUE TIMEOUT 400)
# Scheduling only (tools/test.sh, docs/benchmarks.md "Test suite time"): the real-time tests
# (RUN_SERIAL above) carry the label `realtime`, which tools/test.sh runs apart from the rest; the
# long CLI scripts start first (COST: seconds, roughly, under the sanitizers) instead of trailing
# behind the unit tests on one core.
set_tests_properties(calibrate_cli_tests two_process_tests field_process_tests PROPERTIES LABELS realtime)
if(EHSTEER_NODE)
  set_tests_properties(vt_browser_tests PROPERTIES LABELS realtime)
endif()
set_tests_properties(cli_tests PROPERTIES COST 40)
set_tests_properties(bad_input_tests can_cli_tests field_cli_tests PROPERTIES COST 10)
set_tests_properties(faults_cli_tests vt_cli_tests PROPERTIES COST 4)
