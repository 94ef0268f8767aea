// The GeoJSON path parser (guidance/path_file.h) on arbitrary text, with sharp corners and
// with rounded ones (corner radius 5 m), in local coordinates of the file's first point.
// Properties: no crash, hang or undefined behaviour; bad input is a ConfigError naming the
// file and nothing else escapes; an accepted path has at least 2 points and a finite positive
// length, and its start, middle and end are finite.
// Known and left to the input-size work (issue 10 section 3): 100 000 nested arrays overflow the
// stack in nlohmann::json's dump() while the error message is formatted. libFuzzer's default
// -max_len of 4096 bytes cannot nest that deep (2 000 closed levels pass).
#include <cmath>
#include <string>

#include <fmt/format.h>

#include "common/error.h"
#include "fuzz_support.h"
#include "guidance/path_file.h"

namespace {

void CheckFinite(const ehsteer::guidance::PathPoint& p, const char* where) {
  EHSTEER_FUZZ_CHECK(std::isfinite(p.x_m) && std::isfinite(p.y_m) &&
                         std::isfinite(p.heading_rad) && std::isfinite(p.curvature_per_m),
                     fmt::format("{} of the path is not finite: x {} y {} heading {} curvature {}",
                                 where, p.x_m, p.y_m, p.heading_rad, p.curvature_per_m));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace ehsteer;
  const std::string text(reinterpret_cast<const char*>(data), size);
  for (const double radius_m : {0.0, 5.0}) {
    guidance::PathFileOptions options;
    options.corner_radius_m = radius_m;
    try {
      const guidance::LoadedPath loaded = guidance::ParsePathGeoJson(text, "fuzz.geojson", options);
      EHSTEER_FUZZ_CHECK(loaded.points >= 2, fmt::format("path of {} points", loaded.points));
      const double length = loaded.path.length_m();
      EHSTEER_FUZZ_CHECK(!loaded.path.empty() && std::isfinite(length) && length > 0.0,
                         fmt::format("path length {} m", length));
      CheckFinite(loaded.path.Start(), "start");
      CheckFinite(loaded.path.At(0.5 * length), "middle");
      CheckFinite(loaded.path.End(), "end");
    } catch (const ConfigError& e) {
      EHSTEER_FUZZ_CHECK(std::string(e.what()).find("fuzz.geojson") != std::string::npos,
                         std::string("error does not name the file: ") + e.what());
    }
  }
  return 0;
}
