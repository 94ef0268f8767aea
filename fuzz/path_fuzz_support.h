// Shared by the path-file harnesses (path_csv_fuzz.cc, path_geojson_fuzz.cc): one parser of
// guidance/path_file.h on arbitrary text, with sharp corners and with rounded ones (corner
// radius 5 m), in local coordinates of the file's first point.
// Properties: no crash, hang or undefined behaviour; bad input is a ConfigError naming the
// file and nothing else escapes; an accepted path has at least 2 points and a finite positive
// length, and its start, middle and end are finite.
#pragma once

#include <cmath>
#include <string>

#include <fmt/format.h>

#include "common/error.h"
#include "fuzz_support.h"
#include "guidance/path_file.h"

namespace ehsteer::fuzz {

inline void CheckPathPointFinite(const guidance::PathPoint& p, const char* where) {
  EHSTEER_FUZZ_CHECK(std::isfinite(p.x_m) && std::isfinite(p.y_m) &&
                         std::isfinite(p.heading_rad) && std::isfinite(p.curvature_per_m),
                     fmt::format("{} of the path is not finite: x {} y {} heading {} curvature {}",
                                 where, p.x_m, p.y_m, p.heading_rad, p.curvature_per_m));
}

using PathParser = guidance::LoadedPath (*)(const std::string& text, const std::string& origin_name,
                                            const guidance::PathFileOptions& options);

/// Runs `parse` on `text` (named `file_name`) at corner radius 0 and 5 m and checks the properties.
inline void FuzzPathParser(PathParser parse, const std::string& text, const std::string& file_name) {
  for (const double radius_m : {0.0, 5.0}) {
    guidance::PathFileOptions options;
    options.corner_radius_m = radius_m;
    try {
      const guidance::LoadedPath loaded = parse(text, file_name, options);
      EHSTEER_FUZZ_CHECK(loaded.points >= 2, fmt::format("path of {} points", loaded.points));
      const double length = loaded.path.length_m();
      EHSTEER_FUZZ_CHECK(!loaded.path.empty() && std::isfinite(length) && length > 0.0,
                         fmt::format("path length {} m", length));
      CheckPathPointFinite(loaded.path.Start(), "start");
      CheckPathPointFinite(loaded.path.At(0.5 * length), "middle");
      CheckPathPointFinite(loaded.path.End(), "end");
    } catch (const ConfigError& e) {
      EHSTEER_FUZZ_CHECK(std::string(e.what()).find(file_name) != std::string::npos,
                         std::string("error does not name the file: ") + e.what());
    }
  }
}

}  // namespace ehsteer::fuzz
