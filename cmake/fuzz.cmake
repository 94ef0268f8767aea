# -DEHSTEER_FUZZ=ON: checks that the compiler links libFuzzer, then instruments everything built
# here for coverage (fuzzer-no-link) under AddressSanitizer and UndefinedBehaviorSanitizer.
# Without libFuzzer (GCC, or clang without libclang-rt-14-dev) nothing is instrumented and
# fuzz/CMakeLists.txt registers one test per harness that skips with EHSTEER_FUZZ_SKIP_REASON.
include(CheckCXXSourceCompiles)
set(EHSTEER_FUZZ_SKIP_REASON "")
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  set(EHSTEER_FUZZ_SKIP_REASON
      "compiler ${CMAKE_CXX_COMPILER} is ${CMAKE_CXX_COMPILER_ID}: libFuzzer needs clang (Debian packages clang and libclang-rt-14-dev; configure with -DCMAKE_CXX_COMPILER=clang++)")
else()
  set(CMAKE_REQUIRED_FLAGS "-fsanitize=fuzzer,address,undefined")
  set(CMAKE_REQUIRED_LINK_OPTIONS "-fsanitize=fuzzer,address,undefined")
  check_cxx_source_compiles([[
    #include <cstddef>
    #include <cstdint>
    extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t*, std::size_t) { return 0; }
  ]] EHSTEER_HAVE_LIBFUZZER)
  unset(CMAKE_REQUIRED_FLAGS)
  unset(CMAKE_REQUIRED_LINK_OPTIONS)
  if(NOT EHSTEER_HAVE_LIBFUZZER)
    set(EHSTEER_FUZZ_SKIP_REASON
        "${CMAKE_CXX_COMPILER} cannot link -fsanitize=fuzzer (Debian package libclang-rt-14-dev missing?)")
  endif()
endif()

if(EHSTEER_FUZZ_SKIP_REASON)
  message(STATUS "fuzz harnesses will skip: ${EHSTEER_FUZZ_SKIP_REASON}")
else()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer -g1)  # line tables: enough for the reports
  add_link_options(-fsanitize=address,undefined)
endif()
