add_library(ehsteer_common STATIC error.cc file.cc table.cc)
target_include_directories(ehsteer_common PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(ehsteer_common PUBLIC fmt::fmt)

# Test support: a counting global operator new (common/test/counting_allocator.h).
add_library(ehsteer_counting_allocator STATIC test/counting_allocator.cc)
target_include_directories(ehsteer_counting_allocator PUBLIC ${PROJECT_SOURCE_DIR}/src)

ehsteer_add_tests(common_tests
  SOURCES test/time_test.cc test/file_test.cc test/error_test.cc test/table_test.cc
  LIBS ehsteer_common ehsteer_counting_allocator)
