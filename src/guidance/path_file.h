// Reference paths from files (auto-guidance input) and the reference path to a file (plots).
//
// Formats (docs/guidance.md "Path files"):
//   CSV     : a header row is required; columns are found by name, either x_m,y_m (local east /
//             north [m]) or lat_deg,lon_deg[,height_m] (WGS84 [deg], ellipsoidal height [m]);
//             other columns are ignored; '#' comment lines and blank lines are skipped.
//   GeoJSON : a Feature with a LineString geometry, a FeatureCollection (its first LineString
//             feature) or a bare LineString; positions [lon_deg, lat_deg(, height_m)] (RFC 7946).
// Geodetic points go to local ENU through vehicle::LocalFrame with origin
//   PathFileOptions::origin, or else (lat, lon, 0) of the file's first point;
// the up component is dropped (the path is planar).
// The points become a polyline; with corner_radius_m = R > 0 every corner is rounded
// (MakeFilletedPolyline): for a corner P with incoming / outgoing unit directions u1, u2 and
// signed turn phi = angle(u1 -> u2),
//   t  = min(R tan(|phi|/2), |P - P_prev| / 2, |P_next - P| / 2)    (tangent distance)
//   R' = t / tan(|phi|/2)                                            (radius actually used)
//   line ... -> P - t u1, arc of radius R' (centre on the turning side), sweep |phi|, to P + t u2
// so position and heading are continuous and the curvature is d/R' on the arc (d = sign(phi)).
// Collinear points (|phi| < 1e-9 rad) are merged; repeated points are dropped.
// Errors: ConfigError naming the file, the CSV line or JSON pointer, the field and the value.
// Loading allocates; do it before the control loop.
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <string>

#include "guidance/path.h"
#include "vehicle/geodetic.h"

namespace ehsteer::guidance {

struct PathFileOptions {
  /// > 0: each polyline corner becomes a tangent arc of this radius (clamped so it fits half of
  /// each adjacent piece); 0: sharp corners (Path::AddPolyline).
  double corner_radius_m = 0.0;
  /// Local frame origin for lat/lon files; empty: the file's first point, at height 0.
  std::optional<vehicle::Geodetic> origin;
};

struct LoadedPath {
  Path path;
  std::optional<vehicle::Geodetic> origin;  ///< the local frame origin, set for geodetic files
  std::string format;                       ///< "csv-local", "csv-geodetic" or "geojson"
  std::size_t points = 0;                   ///< points read from the file (before merging)
};

/// Loads by extension: .csv -> ParsePathCsv, .geojson / .json -> ParsePathGeoJson.
LoadedPath LoadPathFile(const std::string& file, const PathFileOptions& options = {});
/// origin_name names the text in error messages (the file name when loaded from a file).
LoadedPath ParsePathCsv(const std::string& text, const std::string& origin_name,
                        const PathFileOptions& options = {});
LoadedPath ParsePathGeoJson(const std::string& text, const std::string& origin_name,
                            const PathFileOptions& options = {});

/// Writes s_m,x_m,y_m,heading_deg,curvature_per_m sampled every spacing_m from s = 0, plus the
/// end point (for plots of the reference path; the file loads back as a local CSV path).
void WritePathCsv(const Path& path, const std::string& file, double spacing_m = 0.1);

/// The corner rounding described above; corner_radius_m = 0 is Path::AddPolyline. Throws
/// ConfigError for fewer than 2 distinct points, non-finite points, a negative radius, or
/// (radius > 0) a corner that reverses the direction (|phi| = pi cannot be rounded).
Path MakeFilletedPolyline(std::span<const Waypoint> pts, double corner_radius_m);

}  // namespace ehsteer::guidance
