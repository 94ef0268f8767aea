#include "guidance/path_file.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "common/error.h"
#include "common/file.h"
#include "common/units.h"

namespace ehsteer::guidance {
namespace {

using nlohmann::json;
using vehicle::Geodetic;

/// Same as Path's shortest piece: closer points are one point.
constexpr double kMinPieceM = 1e-9;
/// Turns below this are straight on (merged); within it of pi the path reverses.
constexpr double kCollinearRad = 1e-9;
/// WritePathCsv refuses to write more rows than this (a spacing typo, not a plot).
constexpr double kMaxCsvRows = 1e7;
/// Values longer than this are cut in error messages (a JSON array can be a whole file).
constexpr std::size_t kMaxQuotedChars = 60;

constexpr std::string_view kWhitespace = " \t\r\n";

std::string_view Trim(std::string_view s) {
  const std::size_t first = s.find_first_not_of(kWhitespace);
  if (first == std::string_view::npos) return {};
  return s.substr(first, s.find_last_not_of(kWhitespace) - first + 1);
}

/// s in double quotes, cut to max_chars (file names are never cut).
std::string Quote(std::string_view s, std::size_t max_chars = kMaxQuotedChars) {
  if (s.size() > max_chars) return fmt::format("\"{}...\"", s.substr(0, max_chars));
  return fmt::format("\"{}\"", s);
}

std::string QuoteFile(std::string_view file) { return Quote(file, std::string_view::npos); }

std::string Shorten(std::string s) {
  if (s.size() > kMaxQuotedChars) s = s.substr(0, kMaxQuotedChars) + "...";
  return s;
}

/// A decimal number taking the whole of s ("1.5", "-2e3", "+4"); "inf" / "nan" parse (and are
/// rejected as non-finite by the caller); overflow comes back as infinity.
std::optional<double> ParseNumber(std::string_view s) {
  if (s.starts_with('+')) {
    s.remove_prefix(1);
    if (s.starts_with('+') || s.starts_with('-')) return std::nullopt;
  }
  if (s.empty()) return std::nullopt;
  double v = 0.0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec == std::errc::invalid_argument || end != s.data() + s.size()) return std::nullopt;
  // Out of range: strtod gives +-HUGE_VAL (infinity) on overflow and 0 or a subnormal on
  // underflow, which is what the caller needs to tell the two apart.
  if (ec == std::errc::result_out_of_range) return std::strtod(std::string(s).c_str(), nullptr);
  return v;
}

void ValidateOptions(const PathFileOptions& options) {
  RequireNonNegative("path_file.corner_radius_m", options.corner_radius_m);
  if (options.origin) {
    RequireInRange("path_file.origin.lat_deg", options.origin->lat_deg, -90.0, 90.0);
    RequireInRange("path_file.origin.lon_deg", options.origin->lon_deg, -180.0, 180.0);
    RequireInRange("path_file.origin.height_m", options.origin->height_m, -1.0e4, 1.0e5);
  }
}

/// Throws unless lat, lon are in range; *_field name them, *_text show them as written.
void RequireLatLon(const Geodetic& g, const std::string& lat_field, const std::string& lat_text,
                   const std::string& lon_field, const std::string& lon_text) {
  if (!(g.lat_deg >= -90.0 && g.lat_deg <= 90.0)) {
    ThrowConfigError(lat_field, lat_text, "latitude must be in [-90, 90]");
  }
  if (!(g.lon_deg >= -180.0 && g.lon_deg <= 180.0)) {
    ThrowConfigError(lon_field, lon_text, "longitude must be in [-180, 180]");
  }
}

/// Geodetic points to local east / north; returns the origin used.
Geodetic ToLocal(const std::vector<Geodetic>& geo, const PathFileOptions& options,
                 std::vector<Waypoint>& local) {
  const Geodetic origin =
      options.origin ? *options.origin : Geodetic{geo.front().lat_deg, geo.front().lon_deg, 0.0};
  const vehicle::LocalFrame frame(origin.lat_deg, origin.lon_deg, origin.height_m);
  local.clear();
  local.reserve(geo.size());
  for (const Geodetic& g : geo) {
    const vehicle::Enu e = frame.Forward(g);
    local.push_back({e.east_m, e.north_m});
  }
  return origin;
}

/// The common tail of the parsers: at least two distinct points, then the (rounded) polyline.
LoadedPath Finish(const std::vector<Waypoint>& pts, std::size_t points_read,
                  const std::string& origin_name, const PathFileOptions& options) {
  std::size_t distinct = pts.empty() ? 0 : 1;
  for (std::size_t i = 1; i < pts.size(); ++i) {
    const Waypoint& a = pts[i - 1];
    const Waypoint& b = pts[i];
    if (std::hypot(b.x_m - a.x_m, b.y_m - a.y_m) >= kMinPieceM) ++distinct;
  }
  if (distinct < 2) {
    ThrowConfigError(fmt::format("{}: points", origin_name), fmt::format("{}", distinct),
                     fmt::format("a path needs at least 2 distinct points ({} read)", points_read));
  }
  LoadedPath loaded;
  try {
    loaded.path = MakeFilletedPolyline(pts, options.corner_radius_m);
  } catch (const ConfigError& e) {
    throw ConfigError(fmt::format("{}: {}", origin_name, e.what()));
  }
  loaded.points = points_read;
  return loaded;
}

// ---- CSV ----

std::vector<std::string_view> SplitCells(std::string_view line) {
  std::vector<std::string_view> cells;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    std::string_view cell = Trim(line.substr(
        start, comma == std::string_view::npos ? std::string_view::npos : comma - start));
    // Spreadsheets quote some fields; quoted commas are not supported.
    if (cell.size() >= 2 && cell.front() == '"' && cell.back() == '"') {
      cell = Trim(cell.substr(1, cell.size() - 2));
    }
    cells.push_back(cell);
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return cells;
}

struct CsvColumns {
  std::map<std::string, std::size_t, std::less<>> index;  // name -> column
  std::string found;                                      // for messages
  std::optional<std::size_t> Find(std::string_view name) const {
    const auto it = index.find(name);
    return it == index.end() ? std::nullopt : std::optional<std::size_t>(it->second);
  }
};

double CsvNumber(const std::vector<std::string_view>& cells, std::size_t column,
                 std::string_view name, const std::string& where) {
  const std::string field = fmt::format("{}: {}", where, name);
  if (column >= cells.size()) {
    ThrowConfigError(field, "\"\"",
                     fmt::format("missing (the row has {} fields, the column is number {})",
                                 cells.size(), column + 1));
  }
  const std::optional<double> v = ParseNumber(cells[column]);
  if (!v) ThrowConfigError(field, Quote(cells[column]), "not a number");
  if (!std::isfinite(*v)) ThrowConfigError(field, Quote(cells[column]), "must be finite");
  return *v;
}

// ---- GeoJSON ----

/// The member `key` of object j, or nullptr.
const json* Member(const json& j, const char* key) {
  const auto it = j.find(key);
  return it == j.end() ? nullptr : &*it;
}

const json& RequireMember(const json& j, const std::string& ptr, const char* key,
                          const std::string& origin_name) {
  const json* m = Member(j, key);
  if (m == nullptr) {
    ThrowConfigError(fmt::format("{}: {}/{}", origin_name, ptr, key), "(absent)",
                     "required member is missing");
  }
  return *m;
}

std::string RequireString(const json& j, const std::string& ptr, const std::string& origin_name) {
  if (!j.is_string()) {
    ThrowConfigError(fmt::format("{}: {}", origin_name, ptr), Shorten(j.dump()),
                     "must be a string");
  }
  return j.get<std::string>();
}

double JsonNumber(const json& j, const std::string& ptr, const std::string& origin_name) {
  const std::string field = fmt::format("{}: {}", origin_name, ptr);
  if (!j.is_number()) ThrowConfigError(field, Shorten(j.dump()), "not a number");
  const double v = j.get<double>();
  if (!std::isfinite(v)) ThrowConfigError(field, Shorten(j.dump()), "must be finite");
  return v;
}

/// The LineString geometry object in the document and its JSON pointer.
std::pair<const json*, std::string> FindLineString(const json& root,
                                                   const std::string& origin_name) {
  if (!root.is_object()) {
    ThrowConfigError(fmt::format("{}: (root)", origin_name), Shorten(root.dump()),
                     "must be a GeoJSON object");
  }
  const std::string type =
      RequireString(RequireMember(root, "", "type", origin_name), "/type", origin_name);
  if (type == "LineString") return {&root, ""};
  if (type == "Feature") {
    const json& geometry = RequireMember(root, "", "geometry", origin_name);
    if (!geometry.is_object()) {
      ThrowConfigError(fmt::format("{}: /geometry", origin_name), Shorten(geometry.dump()),
                       "must be a LineString geometry object");
    }
    const std::string gtype = RequireString(
        RequireMember(geometry, "/geometry", "type", origin_name), "/geometry/type", origin_name);
    if (gtype != "LineString") {
      ThrowConfigError(fmt::format("{}: /geometry/type", origin_name), Quote(gtype),
                       "geometry type must be \"LineString\"");
    }
    return {&geometry, "/geometry"};
  }
  if (type == "FeatureCollection") {
    const json& features = RequireMember(root, "", "features", origin_name);
    if (!features.is_array()) {
      ThrowConfigError(fmt::format("{}: /features", origin_name), Shorten(features.dump()),
                       "must be an array");
    }
    std::string types_found;
    for (std::size_t i = 0; i < features.size(); ++i) {
      const json& f = features[i];
      const json* g = f.is_object() ? Member(f, "geometry") : nullptr;
      const json* gtype = g != nullptr && g->is_object() ? Member(*g, "type") : nullptr;
      const std::string name =
          gtype != nullptr && gtype->is_string() ? gtype->get<std::string>() : "(none)";
      if (name == "LineString") return {g, fmt::format("/features/{}/geometry", i)};
      types_found += (types_found.empty() ? "" : ", ") + name;
    }
    ThrowConfigError(fmt::format("{}: /features", origin_name),
                     fmt::format("{} features", features.size()),
                     fmt::format("no feature has a LineString geometry (geometry types found: {})",
                                 types_found.empty() ? "none" : types_found));
  }
  ThrowConfigError(fmt::format("{}: /type", origin_name), Quote(type),
                   "must be \"LineString\" (or a \"Feature\" / \"FeatureCollection\" holding one)");
}

// ---- Fillets ----

/// Appends to a path whose first piece may still be missing (a sub-nanometre first line).
class FilletBuilder {
 public:
  FilletBuilder(Waypoint start, double heading_rad) : start_(start), heading_rad_(heading_rad) {}

  /// Straight on to (about) target. Later pieces continue the current end pose exactly, so the
  /// heading is continuous by construction and only round-off separates the end from target.
  void LineTo(const Waypoint& target) {
    if (path_.empty()) {
      if (std::hypot(target.x_m - start_.x_m, target.y_m - start_.y_m) < kMinPieceM) return;
      path_.AddLine(start_.x_m, start_.y_m, target.x_m, target.y_m);
      return;
    }
    const PathPoint e = path_.End();
    const double along = (target.x_m - e.x_m) * std::cos(e.heading_rad) +
                         (target.y_m - e.y_m) * std::sin(e.heading_rad);
    if (along >= kMinPieceM) path_.AddStraight(along);
  }

  void Turn(double radius_m, double sweep_rad, int direction) {
    if (!path_.empty()) {
      path_.AddTurn(radius_m, sweep_rad, direction);
      return;
    }
    const double d = direction;
    const double cx = start_.x_m - d * radius_m * std::sin(heading_rad_);
    const double cy = start_.y_m + d * radius_m * std::cos(heading_rad_);
    path_.AddArc(cx, cy, radius_m, std::atan2(start_.y_m - cy, start_.x_m - cx), sweep_rad,
                 direction);
  }

  Path Take() { return std::move(path_); }

 private:
  Waypoint start_;
  double heading_rad_;
  Path path_;
};

}  // namespace

Path MakeFilletedPolyline(std::span<const Waypoint> pts, double corner_radius_m) {
  RequireNonNegative("corner_radius_m", corner_radius_m);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    RequireFinite(fmt::format("polyline[{}].x_m", i), pts[i].x_m);
    RequireFinite(fmt::format("polyline[{}].y_m", i), pts[i].y_m);
  }
  if (corner_radius_m == 0.0) {
    Path path;
    path.AddPolyline(pts);
    return path;
  }

  // Drop repeated points and merge straight-on points into one piece (the turn is measured
  // against the merged piece, so a long run of tiny bends cannot drift unnoticed).
  std::vector<std::size_t> kept;  // indices into pts
  kept.reserve(pts.size());
  const auto turn = [&](std::size_t a, std::size_t b, std::size_t c) {
    const double ux = pts[b].x_m - pts[a].x_m, uy = pts[b].y_m - pts[a].y_m;
    const double vx = pts[c].x_m - pts[b].x_m, vy = pts[c].y_m - pts[b].y_m;
    return std::atan2(ux * vy - uy * vx, ux * vx + uy * vy);
  };
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (!kept.empty()) {
      const Waypoint& last = pts[kept.back()];
      if (std::hypot(pts[i].x_m - last.x_m, pts[i].y_m - last.y_m) < kMinPieceM) continue;
    }
    if (kept.size() >= 2 && std::abs(turn(kept[kept.size() - 2], kept.back(), i)) < kCollinearRad) {
      kept.back() = i;
      continue;
    }
    kept.push_back(i);
  }
  if (kept.size() < 2) {
    ThrowConfigError("polyline.size", fmt::format("{} distinct", kept.size()),
                     "needs 2 or more distinct points");
  }

  const std::size_t n = kept.size();
  std::vector<double> piece_m(n - 1);
  std::vector<Waypoint> dir(n - 1);  // unit direction of each piece
  for (std::size_t j = 0; j + 1 < n; ++j) {
    const Waypoint& a = pts[kept[j]];
    const Waypoint& b = pts[kept[j + 1]];
    piece_m[j] = std::hypot(b.x_m - a.x_m, b.y_m - a.y_m);
    dir[j] = {(b.x_m - a.x_m) / piece_m[j], (b.y_m - a.y_m) / piece_m[j]};
  }

  FilletBuilder builder(pts[kept[0]], std::atan2(dir[0].y_m, dir[0].x_m));
  for (std::size_t j = 1; j + 1 < n; ++j) {
    const Waypoint& p = pts[kept[j]];
    const double phi = turn(kept[j - 1], kept[j], kept[j + 1]);
    if (std::abs(phi) > kPi - kCollinearRad) {
      ThrowConfigError(fmt::format("polyline[{}]", kept[j]), fmt::format("({}, {})", p.x_m, p.y_m),
                       "the path turns back on itself here (180 deg); a reversal cannot be "
                       "rounded (use corner_radius_m = 0 or add points)");
    }
    const double half_tan = std::tan(std::abs(phi) / 2.0);
    const double t_m =
        std::min({corner_radius_m * half_tan, piece_m[j - 1] / 2.0, piece_m[j] / 2.0});
    const double radius_m = t_m / half_tan;
    builder.LineTo({p.x_m - t_m * dir[j - 1].x_m, p.y_m - t_m * dir[j - 1].y_m});
    builder.Turn(radius_m, std::abs(phi), phi > 0.0 ? 1 : -1);
  }
  builder.LineTo(pts[kept[n - 1]]);
  return builder.Take();
}

LoadedPath ParsePathCsv(const std::string& text, const std::string& origin_name,
                        const PathFileOptions& options) {
  ValidateOptions(options);
  std::string_view rest(text);
  if (rest.starts_with("\xEF\xBB\xBF")) rest.remove_prefix(3);  // UTF-8 byte-order mark

  std::optional<CsvColumns> columns;
  bool geodetic = false;
  std::size_t col_a = 0, col_b = 0;  // x_m, y_m or lat_deg, lon_deg
  std::optional<std::size_t> col_h;
  std::vector<Waypoint> local;
  std::vector<Geodetic> geo;

  std::size_t line_no = 0;
  while (!rest.empty()) {
    const std::size_t nl = rest.find('\n');
    const std::string_view line = Trim(rest.substr(0, nl));
    rest = nl == std::string_view::npos ? std::string_view{} : rest.substr(nl + 1);
    ++line_no;
    if (line.empty() || line.front() == '#') continue;
    const std::vector<std::string_view> cells = SplitCells(line);
    const std::string where = fmt::format("{}:{}", origin_name, line_no);

    if (!columns) {
      columns.emplace();
      for (std::size_t c = 0; c < cells.size(); ++c) {
        const std::string name(cells[c]);
        const bool ours = name == "x_m" || name == "y_m" || name == "lat_deg" ||
                          name == "lon_deg" || name == "height_m";
        if (!columns->index.emplace(name, c).second && ours) {
          ThrowConfigError(fmt::format("{}: header", where), Quote(line),
                           fmt::format("column {} appears twice", name));
        }
        columns->found += (c == 0 ? "" : ", ") + name;
      }
      const auto x = columns->Find("x_m"), y = columns->Find("y_m");
      const auto lat = columns->Find("lat_deg"), lon = columns->Find("lon_deg");
      const bool has_local = x && y;
      const bool has_geo = lat && lon;
      if (has_local && has_geo) {
        ThrowConfigError(fmt::format("{}: header", where), Quote(line),
                         "has both x_m,y_m and lat_deg,lon_deg columns; keep one pair");
      }
      if (!has_local && !has_geo) {
        ThrowConfigError(fmt::format("{}: header", where), Quote(line),
                         fmt::format("a header row naming columns x_m,y_m (local metres) or "
                                     "lat_deg,lon_deg (WGS84) is required; found: {}",
                                     columns->found));
      }
      geodetic = has_geo;
      col_a = geodetic ? *lat : *x;
      col_b = geodetic ? *lon : *y;
      if (geodetic) col_h = columns->Find("height_m");
      continue;
    }

    if (!geodetic) {
      local.push_back(
          {CsvNumber(cells, col_a, "x_m", where), CsvNumber(cells, col_b, "y_m", where)});
      continue;
    }
    Geodetic g;
    g.lat_deg = CsvNumber(cells, col_a, "lat_deg", where);
    g.lon_deg = CsvNumber(cells, col_b, "lon_deg", where);
    if (col_h) g.height_m = CsvNumber(cells, *col_h, "height_m", where);
    RequireLatLon(g, fmt::format("{}: lat_deg", where), Quote(cells[col_a]),
                  fmt::format("{}: lon_deg", where), Quote(cells[col_b]));
    geo.push_back(g);
  }
  if (!columns) {
    ThrowConfigError(fmt::format("{}: header", origin_name), "(none)",
                     "the text is empty or only comments; a header row naming columns x_m,y_m "
                     "or lat_deg,lon_deg is required");
  }

  std::optional<Geodetic> origin;
  if (geodetic && !geo.empty()) origin = ToLocal(geo, options, local);
  LoadedPath loaded = Finish(local, geodetic ? geo.size() : local.size(), origin_name, options);
  loaded.origin = origin;
  loaded.format = geodetic ? "csv-geodetic" : "csv-local";
  return loaded;
}

namespace {

// Arrays and objects nested deeper than this are refused before parsing: a GeoJSON LineString
// needs 4 levels (FeatureCollection > features > coordinates > position), and formatting or
// freeing a 100 000-deep document recurses once per level (a stack overflow).
constexpr int kMaxJsonNesting = 64;

void RequireShallowJson(std::string_view text, const std::string& origin_name) {
  int depth = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\') {
        ++i;
      } else if (c == '"') {
        in_string = false;
      }
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxJsonNesting) {
        throw ConfigError(fmt::format("{}: byte {}: JSON nested deeper than {} levels", origin_name,
                                      i + 1, kMaxJsonNesting));
      }
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
}

}  // namespace

LoadedPath ParsePathGeoJson(const std::string& text, const std::string& origin_name,
                            const PathFileOptions& options) {
  ValidateOptions(options);
  RequireShallowJson(text, origin_name);
  json root;
  try {
    root = json::parse(text);
  } catch (const json::parse_error& e) {
    // e.byte is nlohmann's count of bytes read when the error was seen (1-based position).
    throw ConfigError(
        fmt::format("{}: byte {}: JSON syntax error: {}", origin_name, e.byte, e.what()));
  } catch (const json::exception& e) {
    // e.g. a number too large for a double (1e999): nlohmann's out_of_range.406.
    std::string why = e.what();  // "[json.exception.out_of_range.406] number overflow ..."
    if (const auto end = why.find("] "); end != std::string::npos) why = why.substr(end + 2);
    throw ConfigError(fmt::format("{}: JSON value out of range: {}", origin_name, why));
  }
  const auto [geometry, gptr] = FindLineString(root, origin_name);
  const std::string cptr = gptr + "/coordinates";
  const json& coords = RequireMember(*geometry, gptr, "coordinates", origin_name);
  if (!coords.is_array()) {
    ThrowConfigError(fmt::format("{}: {}", origin_name, cptr), Shorten(coords.dump()),
                     "must be an array of positions [lon, lat(, height)]");
  }
  std::vector<Geodetic> geo;
  geo.reserve(coords.size());
  for (std::size_t i = 0; i < coords.size(); ++i) {
    const std::string ptr = fmt::format("{}/{}", cptr, i);
    const json& pos = coords[i];
    // RFC 7946 3.1.1: [longitude, latitude, optional altitude]; further elements are ignored.
    if (!pos.is_array() || pos.size() < 2) {
      ThrowConfigError(fmt::format("{}: {}", origin_name, ptr), Shorten(pos.dump()),
                       "a position must be an array [lon, lat(, height)]");
    }
    Geodetic g;
    g.lon_deg = JsonNumber(pos[0], ptr + "/0", origin_name);
    g.lat_deg = JsonNumber(pos[1], ptr + "/1", origin_name);
    if (pos.size() >= 3) g.height_m = JsonNumber(pos[2], ptr + "/2", origin_name);
    RequireLatLon(g, fmt::format("{}: {}/1", origin_name, ptr), Shorten(pos[1].dump()),
                  fmt::format("{}: {}/0", origin_name, ptr), Shorten(pos[0].dump()));
    geo.push_back(g);
  }
  std::vector<Waypoint> local;
  std::optional<Geodetic> origin;
  if (!geo.empty()) origin = ToLocal(geo, options, local);
  LoadedPath loaded = Finish(local, geo.size(), origin_name, options);
  loaded.origin = origin;
  loaded.format = "geojson";
  return loaded;
}

namespace {

std::string ReadFile(const std::string& file) {
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec)) {
    ThrowConfigError("path.file", QuoteFile(file), "is a directory, not a file");
  }
  if (!std::filesystem::exists(file, ec)) {
    ThrowConfigError("path.file", QuoteFile(file),
                     fmt::format("cannot be opened: {}", std::strerror(ENOENT)));
  }
  return ReadRegularFile("path.file", file, kMaxPathFileBytes);  // no devices, at most 64 MiB
}

}  // namespace

LoadedPath LoadPathFile(const std::string& file, const PathFileOptions& options) {
  std::string ext = std::filesystem::path(file).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".csv") return ParsePathCsv(ReadFile(file), file, options);
  if (ext == ".geojson" || ext == ".json") return ParsePathGeoJson(ReadFile(file), file, options);
  ThrowConfigError(
      "path.file", QuoteFile(file),
      fmt::format("unknown extension {}: expected .csv, .geojson or .json", Quote(ext)));
}

void WritePathCsv(const Path& path, const std::string& file, double spacing_m) {
  RequirePositive("write_path_csv.spacing_m", spacing_m);
  if (path.empty()) ThrowConfigError("write_path_csv.path", "(empty)", "has no segments");
  const double length_m = path.length_m();
  if (length_m / spacing_m > kMaxCsvRows) {
    ThrowConfigError(
        "write_path_csv.spacing_m", fmt::format("{}", spacing_m),
        fmt::format("would write more than {} rows for a path of {} m", kMaxCsvRows, length_m));
  }
  std::string out = "s_m,x_m,y_m,heading_deg,curvature_per_m\n";
  const auto row = [&out](const PathPoint& p) {
    fmt::format_to(std::back_inserter(out), "{},{},{},{},{}\n", p.s_m, p.x_m, p.y_m,
                   RadToDeg(p.heading_rad), p.curvature_per_m);
  };
  // s from an integer count (no accumulated round-off); the end is written once, exactly.
  for (std::size_t k = 0;; ++k) {
    const double s_m = static_cast<double>(k) * spacing_m;
    if (s_m >= length_m - kMinPieceM) break;
    row(path.At(s_m));
  }
  row(path.End());

  std::ofstream f(file, std::ios::binary | std::ios::trunc);
  if (!f) {
    ThrowConfigError("write_path_csv.file", QuoteFile(file),
                     fmt::format("cannot be opened for writing: {}", std::strerror(errno)));
  }
  f.write(out.data(), static_cast<std::streamsize>(out.size()));
  f.close();
  if (!f) ThrowConfigError("write_path_csv.file", QuoteFile(file), "write failed");
}

}  // namespace ehsteer::guidance
