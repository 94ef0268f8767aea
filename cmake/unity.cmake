# Unity builds (CMake's CMAKE_UNITY_BUILD): each target's sources are compiled in batches of
# EHSTEER_UNITY_BATCH files, one compiler run per batch, so the headers every file includes
# (the project's own, the standard library's, and in the sanitizer build their instrumented
# inline code and templates) are parsed, instantiated and optimized once per batch instead of
# once per file (docs/benchmarks.md "Test suite time"). The same sources, the same targets, the
# same tests: only how many compiler runs build them changes.
# A source that cannot share a batch (a name in an anonymous namespace, a macro or a
# `using namespace` that collides with another file of its target) is excluded in its module's
# CMakeLists with set_source_files_properties(... PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON),
# never by editing it. cmake/unity_collisions.py BUILD_DIR [target...] finds them.
# Default: on for a build without a compiler launcher (CI, the quick start, a clean build), off
# with ccache, where a developer's rebuild of one edited file should not recompile its batch.
# -DEHSTEER_UNITY=OFF builds file by file (e.g. to check that every file compiles on its own).
if(CMAKE_CXX_COMPILER_LAUNCHER)
  set(_ehsteer_unity_default OFF)
else()
  set(_ehsteer_unity_default ON)
endif()
option(EHSTEER_UNITY "Compile each target's sources in batches (unity build)" ${_ehsteer_unity_default})
set(EHSTEER_UNITY_BATCH 8 CACHE STRING "Source files per unity batch")
if(EHSTEER_UNITY)
  set(CMAKE_UNITY_BUILD ON)
  set(CMAKE_UNITY_BUILD_BATCH_SIZE ${EHSTEER_UNITY_BATCH})
endif()

# The sources that cannot share a batch with the others of their target, found by compiling all
# of a target's sources as one translation unit (so any batching of the rest is safe); the later
# of two colliding files is compiled on its own. Most are tests that each define a constant of
# the same name (kDt, kPi, ...) in an anonymous namespace. A new source that collides: add it
# here (the build error names it: "redefinition of ... {anonymous}::...").
set(EHSTEER_UNITY_SKIP
  src/apps/vt_commands.cc                       # g_stop (also in process_commands.cc)
  src/can/udp_bus.cc                            # SetError (also in socketcan.cc)
  src/can/test/gnss_range_test.cc               # kGnssSa
  src/control/test/eps_controller_test.cc       # kDt
  src/control/test/smith_controller_test.cc     # kDt, kTol, Engaged
  src/control/test/direction_detector_test.cc   # kDt
  src/ecu/test/gnss_node_test.cc                # kFrameCountTol
  src/ecu/test/path_tracker_node_test.cc        # kLat0Deg, TestFrame, ...
  src/experiments/faults.cc                     # kNodeTickNs
  src/experiments/beyond.cc                     # kNodeTickNs
  src/experiments/test/tune_tracker_test.cc     # Thesis
  src/experiments/test/sweep_test.cc            # Thesis
  src/guidance/test/path_file_test.cc           # kGeomTolM, kAngleTolRad
  src/guidance/test/chained_form_test.cc        # kPi, kDt
  src/guidance/test/no_alloc_test.cc            # its namespace `testing` hides ::testing
  src/plant/test/cylinder_test.cc               # kDt
  src/plant/test/geometry_test.cc               # kMmPerDegTol
  src/plant/test/hydrostatic_valve_test.cc      # kDt, kDtNs
  src/plant/test/pump_test.cc                   # kSupplyPressureTolPa
  src/plant/test/steering_plant_test.cc         # kDtNs
  src/vt/test/vt_server_test.cc                 # kThesisSwitchId
)

# Called at the end of the top-level CMakeLists.txt (after every add_subdirectory): marks the
# files above in the directory of the module that lists them.
function(ehsteer_unity_exclusions)
  if(NOT EHSTEER_UNITY)
    return()
  endif()
  # Only the modules this configuration adds (the fuzz configuration has no apps or vt).
  get_property(added DIRECTORY "${PROJECT_SOURCE_DIR}" PROPERTY SUBDIRECTORIES)
  foreach(file IN LISTS EHSTEER_UNITY_SKIP)
    string(REGEX MATCH "^src/[^/]+" module_dir "${file}")
    if("${PROJECT_SOURCE_DIR}/${module_dir}" IN_LIST added)
      set_source_files_properties("${PROJECT_SOURCE_DIR}/${file}"
        DIRECTORY "${PROJECT_SOURCE_DIR}/${module_dir}"
        PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
    endif()
  endforeach()
endfunction()
