#include "sim/field.h"

#include "common/error.h"
#include "guidance/path_file.h"

namespace ehsteer::sim {

void FieldConfig::Validate() const {
  if (!enabled) return;
  RequireInRange("field.speed_kmh", speed_kmh, 0.1, 40.0);
  tractor.Validate();
  gnss.Validate();
  tracker.Validate();
  RequireInRange("field.origin_lat_deg", origin_lat_deg, -89.0, 89.0);
  RequireInRange("field.origin_lon_deg", origin_lon_deg, -180.0, 180.0);
  RequireInRange("field.origin_height_m", origin_height_m, -500.0, 9000.0);
  RequireInRange("field.initial_lateral_m", initial_lateral_m, -50.0, 50.0);
  RequireInRange("field.initial_heading_deg", initial_heading_deg, -90.0, 90.0);
  RequireInRange("field.rtk_outage_duration_s", rtk_outage_duration_s, 0.0, 1e6);
  RequireInRange("field.load_variation_frac", load_variation_frac, 0.0, 1.0);
  RequireInRange("field.load_variation_correlation_s", load_variation_correlation_s, 1e-3, 100.0);
  if (path.kind == PathKind::kTest1) path.test1.Validate();
  if (path.kind == PathKind::kTest2) path.test2.Validate();
  if (path.kind == PathKind::kFile && path.file.empty()) {
    ThrowConfigError("path.file", "\"\"", "path.kind = \"file\" needs a file");
  }
  RequireInRange("path.corner_radius_m", path.corner_radius_m, 0.0, 1000.0);
}

namespace {
bool Holds(const FieldConfig& f) {
  const LoadedPath& l = f.loaded;
  return l.path && l.spec == f.path && l.origin_lat_deg == f.origin_lat_deg &&
         l.origin_lon_deg == f.origin_lon_deg && l.origin_height_m == f.origin_height_m;
}
}  // namespace

void LoadPath(FieldConfig& f) {
  if (Holds(f)) return;
  f.loaded = {std::make_shared<const guidance::Path>(BuildPath(f)), f.path, f.origin_lat_deg, f.origin_lon_deg,
              f.origin_height_m};
}

std::shared_ptr<const guidance::Path> ReferencePath(const FieldConfig& f) {
  if (Holds(f)) return f.loaded.path;
  return std::make_shared<const guidance::Path>(BuildPath(f));
}

guidance::Path BuildPath(const FieldConfig& f) {
  switch (f.path.kind) {
    case PathKind::kNone: return {};
    case PathKind::kTest1: return guidance::MakeTest1Path(f.path.test1);
    case PathKind::kTest2: return guidance::MakeTest2Path(f.path.test2);
    case PathKind::kFile: {
      guidance::PathFileOptions o;
      o.corner_radius_m = f.path.corner_radius_m;
      o.origin = vehicle::Geodetic{f.origin_lat_deg, f.origin_lon_deg, f.origin_height_m};
      return guidance::LoadPathFile(f.path.file, o).path;
    }
  }
  return {};
}

}  // namespace ehsteer::sim
