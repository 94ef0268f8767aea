// The GeoJSON path parser (guidance/path_file.h) on arbitrary text; the properties checked are
// those of path_fuzz_support.h (no crash; a ConfigError naming the file; an accepted path has
// at least 2 points, a finite positive length and finite start, middle and end).
// Known and left to the input-size work (issue 10 section 3): 100 000 nested arrays overflow the
// stack in nlohmann::json's dump() while the error message is formatted. libFuzzer's default
// -max_len of 4096 bytes cannot nest that deep (2 000 closed levels pass).
#include <cstddef>
#include <cstdint>
#include <string>

#include "path_fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  ehsteer::fuzz::FuzzPathParser(&ehsteer::guidance::ParsePathGeoJson, text, "fuzz.geojson");
  return 0;
}
