cmake_minimum_required(VERSION 3.25)
project(ehsteer VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

option(EHSTEER_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# The libFuzzer harnesses of fuzz/ (clang only, e.g. -DCMAKE_CXX_COMPILER=clang++): this
# configuration builds only them and the libraries they need, not the apps, tests or benchmarks.
option(EHSTEER_FUZZ "Build the libFuzzer harnesses of fuzz/ instead of the apps and tests" OFF)
add_compile_options(-Wall -Wextra -Wpedantic)
if(EHSTEER_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
  # Line tables only (-g1 comes after the build type's -g and wins): every frame of an ASan or
  # UBSan report still has its function, file and line; the full DWARF of types and variables,
  # which only a debugger uses, cost much of the build (docs/benchmarks.md "Test suite time").
  # -DEHSTEER_SANITIZE_DEBUG=-g for a debugging session.
  set(EHSTEER_SANITIZE_DEBUG "-g1" CACHE STRING "Debug-info level of the sanitizer build")
  add_compile_options(${EHSTEER_SANITIZE_DEBUG})
  # -O1 (after the build type's -O2, so it wins), the level AddressSanitizer's documentation
  # recommends: the same checks on every access and every UB site, for a good deal less compile
  # time than -O2's inlining and vectorizing of instrumented code (docs/benchmarks.md "Test
  # suite time"). -DEHSTEER_SANITIZE_OPT=-O2 for the old level.
  set(EHSTEER_SANITIZE_OPT "-O1" CACHE STRING "Optimization level of the sanitizer build")
  add_compile_options(${EHSTEER_SANITIZE_OPT})
endif()
if(EHSTEER_FUZZ)
  include(cmake/fuzz.cmake)
endif()
include(cmake/pch.cmake)
include(cmake/unity.cmake)
include(cmake/linker.cmake)

find_package(fmt REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)
find_package(CLI11 REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(Threads REQUIRED)

enable_testing()
include(GoogleTest)

# ehsteer_add_tests(<target> SOURCES ... LIBS ...): one GoogleTest binary per domain.
function(ehsteer_add_tests target)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${target} ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE ${ARG_LIBS} GTest::gtest_main)
  target_compile_definitions(${target} PRIVATE EHSTEER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(EHSTEER_FUZZ)
    return()  # defined (modules add sources to it) but never built or run: EXCLUDE_FROM_ALL
  endif()
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "EHSTEER_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endfunction()

if(EHSTEER_FUZZ)
  # Libraries only as far as a harness links them (EXCLUDE_FROM_ALL), then the harnesses.
  foreach(dir common can plant control ecu sim vehicle guidance experiments)
    add_subdirectory(src/${dir} EXCLUDE_FROM_ALL)
  endforeach()
  add_subdirectory(fuzz)
  ehsteer_precompile_headers()
  ehsteer_unity_exclusions()
  return()
endif()

add_subdirectory(src/common)
add_subdirectory(src/can)
add_subdirectory(src/plant)
add_subdirectory(src/control)
add_subdirectory(src/ecu)
add_subdirectory(src/sim)
add_subdirectory(src/vehicle)
add_subdirectory(src/guidance)
add_subdirectory(src/vt)
add_subdirectory(src/experiments)
add_subdirectory(src/apps)
# bench/ (Google Benchmark micro-benchmarks) is run by nobody under the sanitizers, where its
# timings would mean nothing: it is built in plain builds only.
if(NOT EHSTEER_SANITIZE)
  add_subdirectory(bench)
endif()

ehsteer_precompile_headers()  # cmake/pch.cmake: every target above
ehsteer_unity_exclusions()    # cmake/unity.cmake
