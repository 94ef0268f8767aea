// The CSV path parser (guidance/path_file.h) on arbitrary text; the properties checked are
// those of path_fuzz_support.h (no crash; a ConfigError naming the file; an accepted path has
// at least 2 points, a finite positive length and finite start, middle and end).
#include <cstddef>
#include <cstdint>
#include <string>

#include "path_fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  ehsteer::fuzz::FuzzPathParser(&ehsteer::guidance::ParsePathCsv, text, "fuzz.csv");
  return 0;
}
