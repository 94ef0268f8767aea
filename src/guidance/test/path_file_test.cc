#include "guidance/path_file.h"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "common/error.h"
#include "common/units.h"

namespace ehsteer::guidance {
namespace {

/// Chords of 0.1 m on R = 5 m are shorter than the arcs by R theta^3 / 24 each (< 1 mm in total)
constexpr double kChordShorteningTolM = 1e-3;
/// The origin read back from the file's decimal text, deg (about 1 um)
constexpr double kOriginTolDeg = 1e-11;
/// The test field's second corner, 200 m from its first: the geodetic projection
constexpr double kFieldCornerTolM = 0.01;

using vehicle::Enu;
using vehicle::Geodetic;
using vehicle::LocalFrame;

constexpr double kGeomTolM = 1e-9;
constexpr double kAngleTolRad = 1e-9;
constexpr double kGeodeticTolM = 1e-3;  ///< the brief's bound for lat/lon files
// Near Suwon, South Korea (the thesis site is at about 37.5 N).
constexpr double kLat0Deg = 37.5;
constexpr double kLon0Deg = 127.0;

namespace fs = std::filesystem;

/// A fresh directory under the system temp dir per test (tests may run as parallel processes).
class PathFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           fmt::format("ehsteer_path_file_{}_{}", ::getpid(), info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string Write(const std::string& name, const std::string& text) const {
    const fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << text;
    return p.string();
  }

  fs::path dir_;
};

std::string ReadAll(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Start point of every segment plus the end point.
std::vector<Waypoint> Vertices(const Path& path) {
  std::vector<Waypoint> v;
  for (const Segment& seg : path.segments()) {
    const PathPoint p = SegmentPoint(seg, 0.0);
    v.push_back({p.x_m, p.y_m});
  }
  const PathPoint e = path.End();
  v.push_back({e.x_m, e.y_m});
  return v;
}

/// Position and heading agree on both sides of every joint.
void ExpectContinuous(const Path& path) {
  const std::vector<Segment>& segs = path.segments();
  for (std::size_t i = 1; i < segs.size(); ++i) {
    const PathPoint a = SegmentPoint(segs[i - 1], segs[i - 1].length_m);
    const PathPoint b = SegmentPoint(segs[i], 0.0);
    const PathPoint at = path.At(segs[i].s0_m);
    EXPECT_NEAR(a.x_m, b.x_m, kGeomTolM) << "joint " << i;
    EXPECT_NEAR(a.y_m, b.y_m, kGeomTolM) << "joint " << i;
    EXPECT_NEAR(WrapToPi(a.heading_rad - b.heading_rad), 0.0, kAngleTolRad) << "joint " << i;
    EXPECT_NEAR(at.x_m, a.x_m, kGeomTolM) << "joint " << i;
    EXPECT_NEAR(at.y_m, a.y_m, kGeomTolM) << "joint " << i;
    EXPECT_NEAR(WrapToPi(at.heading_rad - a.heading_rad), 0.0, kAngleTolRad) << "joint " << i;
  }
}

bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

/// The ConfigError message of f(), or "" (and a test failure) when nothing is thrown.
template <typename F>
std::string ErrorOf(F&& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no ConfigError thrown";
  return "";
}

// ---- Local CSV and WritePathCsv ----

TEST_F(PathFileTest, WrittenCsvHasTheHeaderASampleEverySpacingAndTheEndPoint) {
  const Path path = MakeTest1Path();
  const std::string file = (dir_ / "ref.csv").string();
  WritePathCsv(path, file, 0.5);
  std::istringstream in(ReadAll(file));
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "s_m,x_m,y_m,heading_deg,curvature_per_m");
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::istringstream cells(line);
    std::string cell;
    while (std::getline(cells, cell, ',')) row.push_back(std::stod(cell));
    ASSERT_EQ(row.size(), 5u) << line;
    rows.push_back(row);
  }
  const std::size_t samples = static_cast<std::size_t>(std::ceil(path.length_m() / 0.5));
  ASSERT_EQ(rows.size(), samples + 1);
  for (std::size_t k = 0; k < samples; ++k) {
    const PathPoint p = path.At(static_cast<double>(k) * 0.5);
    EXPECT_DOUBLE_EQ(rows[k][0], static_cast<double>(k) * 0.5);
    EXPECT_DOUBLE_EQ(rows[k][1], p.x_m);
    EXPECT_DOUBLE_EQ(rows[k][2], p.y_m);
    EXPECT_DOUBLE_EQ(rows[k][3], RadToDeg(p.heading_rad));
    EXPECT_DOUBLE_EQ(rows[k][4], p.curvature_per_m);
  }
  EXPECT_DOUBLE_EQ(rows.back()[0], path.length_m());
  EXPECT_DOUBLE_EQ(rows.back()[1], path.End().x_m);
  EXPECT_DOUBLE_EQ(rows.back()[2], path.End().y_m);
  // s = 60 m is on the first U-turn (left, R = 5 m).
  EXPECT_DOUBLE_EQ(rows[120][4], 0.2);
}

TEST_F(PathFileTest, WrittenCsvLoadsBackAsALocalPolylineThroughTheSamples) {
  const Path path = MakeTest1Path();
  const std::string file = (dir_ / "ref.csv").string();
  WritePathCsv(path, file);  // 0.1 m
  const LoadedPath loaded = LoadPathFile(file);
  EXPECT_EQ(loaded.format, "csv-local");
  EXPECT_FALSE(loaded.origin.has_value());
  const std::size_t samples = static_cast<std::size_t>(std::ceil(path.length_m() / 0.1));
  EXPECT_EQ(loaded.points, samples + 1);
  const std::vector<Waypoint> v = Vertices(loaded.path);
  ASSERT_EQ(v.size(), samples + 1);
  for (std::size_t k = 0; k < samples; ++k) {
    const PathPoint p = path.At(static_cast<double>(k) * 0.1);
    EXPECT_NEAR(v[k].x_m, p.x_m, kGeomTolM);
    EXPECT_NEAR(v[k].y_m, p.y_m, kGeomTolM);
  }
  EXPECT_NEAR(v.back().x_m, path.End().x_m, kGeomTolM);
  EXPECT_NEAR(v.back().y_m, path.End().y_m, kGeomTolM);
  // Chords of 0.1 m on R = 5 m are shorter than the arcs by R theta^3 / 24 each (< 1 mm total).
  EXPECT_NEAR(loaded.path.length_m(), path.length_m(), kChordShorteningTolM);
}

TEST_F(PathFileTest, CsvColumnsAreFoundByNameAndCommentsAndBlankLinesAreSkipped) {
  const LoadedPath loaded = ParsePathCsv(
      "\xEF\xBB\xBF# exported by a planner\n"
      "\n"
      "id, y_m ,note,\"x_m\"\r\n"
      "1,0,start,0\r\n"
      "  # a comment between rows\n"
      "2,0,,10\n"
      "3,+5,corner,10\n",
      "mem.csv");
  EXPECT_EQ(loaded.format, "csv-local");
  EXPECT_EQ(loaded.points, 3u);
  const std::vector<Waypoint> v = Vertices(loaded.path);
  ASSERT_EQ(v.size(), 3u);
  EXPECT_NEAR(v[1].x_m, 10.0, kGeomTolM);
  EXPECT_NEAR(v[1].y_m, 0.0, kGeomTolM);
  EXPECT_NEAR(v[2].x_m, 10.0, kGeomTolM);
  EXPECT_NEAR(v[2].y_m, 5.0, kGeomTolM);
}

TEST_F(PathFileTest, SampledStraightLineMergesIntoOneSegmentWhenCornersAreRounded) {
  const std::string file = (dir_ / "line.csv").string();
  WritePathCsv(MakeTest2Path(), file, 0.25);
  PathFileOptions options;
  options.corner_radius_m = 3.0;
  const LoadedPath loaded = LoadPathFile(file, options);
  ASSERT_EQ(loaded.path.segments().size(), 1u);
  EXPECT_NEAR(loaded.path.length_m(), 100.0, kGeomTolM);
}

// ---- Geodetic CSV ----

/// Corners of a 200 m x 60 m field, east then north, as lat/lon about (kLat0Deg, kLon0Deg);
/// unless flat, the far corners are 3 m and 1 m higher.
std::vector<Geodetic> FieldCorners(double height_m, bool flat = false) {
  const double rise_m = flat ? 0.0 : 1.0;
  const LocalFrame frame(kLat0Deg, kLon0Deg, 0.0);
  const std::vector<Enu> enu = {{0.0, 0.0, height_m},
                                {200.0, 0.0, height_m},
                                {200.0, 60.0, height_m + 3.0 * rise_m},
                                {-15.0, 60.0, height_m + rise_m}};
  std::vector<Geodetic> g;
  for (const Enu& e : enu) g.push_back(frame.Reverse(e));
  return g;
}

TEST_F(PathFileTest, GeodeticCsvMatchesLocalFrameAboutTheFirstPointWithinAMillimetre) {
  const std::vector<Geodetic> corners = FieldCorners(42.0);
  std::string text = "lat_deg,lon_deg,height_m,speed_kmh\n";
  for (const Geodetic& g : corners) {
    text += fmt::format("{:.12f},{:.12f},{:.3f},5.5\n", g.lat_deg, g.lon_deg, g.height_m);
  }
  const LoadedPath loaded = LoadPathFile(Write("field.csv", text));
  EXPECT_EQ(loaded.format, "csv-geodetic");
  EXPECT_EQ(loaded.points, corners.size());
  ASSERT_TRUE(loaded.origin.has_value());
  EXPECT_NEAR(loaded.origin->lat_deg, corners[0].lat_deg, kOriginTolDeg);
  EXPECT_NEAR(loaded.origin->lon_deg, corners[0].lon_deg, kOriginTolDeg);
  EXPECT_EQ(loaded.origin->height_m, 0.0);

  const LocalFrame frame(corners[0].lat_deg, corners[0].lon_deg, 0.0);
  const std::vector<Waypoint> v = Vertices(loaded.path);
  ASSERT_EQ(v.size(), corners.size());
  for (std::size_t i = 0; i < v.size(); ++i) {
    const Enu e = frame.Forward(corners[i]);
    EXPECT_NEAR(v[i].x_m, e.east_m, kGeodeticTolM) << i;
    EXPECT_NEAR(v[i].y_m, e.north_m, kGeodeticTolM) << i;
  }
  EXPECT_NEAR(v[1].x_m, 200.0, kFieldCornerTolM);  // the test field, seen from its own first corner
}

TEST_F(PathFileTest, GeodeticCsvUsesTheGivenOrigin) {
  const std::vector<Geodetic> corners = FieldCorners(0.0, true);
  std::string text = "lon_deg,lat_deg\n";
  for (const Geodetic& g : corners) text += fmt::format("{:.12f},{:.12f}\n", g.lon_deg, g.lat_deg);
  PathFileOptions options;
  options.origin = Geodetic{kLat0Deg, kLon0Deg, 0.0};
  const LoadedPath loaded = ParsePathCsv(text, "field.csv", options);
  ASSERT_TRUE(loaded.origin.has_value());
  EXPECT_EQ(loaded.origin->lat_deg, kLat0Deg);
  const std::vector<Waypoint> v = Vertices(loaded.path);
  ASSERT_EQ(v.size(), 4u);
  EXPECT_NEAR(v[0].x_m, 0.0, kGeodeticTolM);
  EXPECT_NEAR(v[1].x_m, 200.0, kGeodeticTolM);
  EXPECT_NEAR(v[2].y_m, 60.0, kGeodeticTolM);
  EXPECT_NEAR(v[3].x_m, -15.0, kGeodeticTolM);
}

// ---- GeoJSON ----

std::string CoordinatesJson(const std::vector<Geodetic>& pts) {
  std::string s = "[";
  for (std::size_t i = 0; i < pts.size(); ++i) {
    s += fmt::format("{}[{:.12f}, {:.12f}, {:.3f}]", i == 0 ? "" : ", ", pts[i].lon_deg,
                     pts[i].lat_deg, pts[i].height_m);
  }
  return s + "]";
}

void ExpectMatchesFrame(const LoadedPath& loaded, const std::vector<Geodetic>& pts) {
  EXPECT_EQ(loaded.format, "geojson");
  EXPECT_EQ(loaded.points, pts.size());
  ASSERT_TRUE(loaded.origin.has_value());
  const LocalFrame frame(pts[0].lat_deg, pts[0].lon_deg, 0.0);
  const std::vector<Waypoint> v = Vertices(loaded.path);
  ASSERT_EQ(v.size(), pts.size());
  for (std::size_t i = 0; i < v.size(); ++i) {
    const Enu e = frame.Forward(pts[i]);
    EXPECT_NEAR(v[i].x_m, e.east_m, kGeodeticTolM) << i;
    EXPECT_NEAR(v[i].y_m, e.north_m, kGeodeticTolM) << i;
  }
}

TEST_F(PathFileTest, GeoJsonFeatureWithALineStringLoads) {
  const std::vector<Geodetic> pts = FieldCorners(30.0);
  const std::string text = R"({"type": "Feature", "properties": {"name": "row 1"},
      "geometry": {"type": "LineString", "coordinates": )" +
                           CoordinatesJson(pts) + "}}";
  ExpectMatchesFrame(LoadPathFile(Write("field.geojson", text)), pts);
}

TEST_F(PathFileTest, GeoJsonFeatureCollectionUsesTheFirstLineStringFeature) {
  const std::vector<Geodetic> pts = FieldCorners(30.0);
  const std::string text = R"({"type": "FeatureCollection", "features": [
      {"type": "Feature", "properties": {}, "geometry": {"type": "Point",
       "coordinates": [127.0, 37.5]}},
      {"type": "Feature", "properties": {}, "geometry": null},
      {"type": "Feature", "properties": {}, "geometry": {"type": "LineString", "coordinates": )" +
                           CoordinatesJson(pts) + R"(}},
      {"type": "Feature", "properties": {}, "geometry": {"type": "LineString",
       "coordinates": [[128.0, 36.0], [128.1, 36.0]]}}]})";
  ExpectMatchesFrame(LoadPathFile(Write("field.json", text)), pts);
}

TEST_F(PathFileTest, BareGeoJsonLineStringLoadsWithTwoElementPositions) {
  const std::vector<Geodetic> pts = FieldCorners(0.0, true);
  std::string text = R"({"type": "LineString", "coordinates": [)";
  for (std::size_t i = 0; i < pts.size(); ++i) {
    text += fmt::format("{}[{:.12f},{:.12f}]", i == 0 ? "" : ",", pts[i].lon_deg, pts[i].lat_deg);
  }
  text += "]}";
  ExpectMatchesFrame(ParsePathGeoJson(text, "bare.geojson"), pts);
}

// ---- Errors ----

TEST_F(PathFileTest, CsvNonNumberNamesFileLineFieldAndValue) {
  const std::string file = Write("field.csv",
                                 "# line 1\n"
                                 "x_m,y_m\n"
                                 "0,0\n"
                                 "\n"
                                 "1,0\n"
                                 "# line 6\n"
                                 "abc,0\n");
  const std::string msg = ErrorOf([&] { LoadPathFile(file); });
  EXPECT_PRED2(Contains, msg, std::string("field.csv:7: x_m = \"abc\": not a number"));
}

TEST_F(PathFileTest, CsvNonFiniteNumbersAreRejected) {
  for (const char* bad : {"nan", "inf", "-infinity", "1e400"}) {
    const std::string msg =
        ErrorOf([&] { ParsePathCsv(fmt::format("x_m,y_m\n0,0\n1,{}\n", bad), "f.csv"); });
    EXPECT_PRED2(Contains, msg, fmt::format("f.csv:3: y_m = \"{}\": must be finite", bad));
  }
}

TEST_F(PathFileTest, CsvMissingCellNamesTheColumn) {
  const std::string msg = ErrorOf([] { ParsePathCsv("x_m,y_m\n0,0\n5\n", "f.csv"); });
  EXPECT_PRED2(Contains, msg, std::string("f.csv:3: y_m"));
  EXPECT_PRED2(Contains, msg, std::string("missing"));
}

TEST_F(PathFileTest, CsvMissingColumnsListWhatWasFound) {
  const std::string msg = ErrorOf([] { ParsePathCsv("s_m,east,north\n0,0,0\n1,1,0\n", "f.csv"); });
  EXPECT_PRED2(Contains, msg, std::string("f.csv:1: header = \"s_m,east,north\""));
  EXPECT_PRED2(Contains, msg, std::string("found: s_m, east, north"));
  EXPECT_PRED2(Contains, ErrorOf([] { ParsePathCsv("x_m,lat_deg\n0,0\n", "f.csv"); }),
               std::string("found: x_m, lat_deg"));
}

TEST_F(PathFileTest, CsvWithoutAHeaderIsRejected) {
  EXPECT_PRED2(Contains, ErrorOf([] { ParsePathCsv("# only a comment\n\n", "f.csv"); }),
               std::string("f.csv: header = (none)"));
  EXPECT_PRED2(Contains, ErrorOf([] { ParsePathCsv("0,1\n1,0\n", "f.csv"); }),
               std::string("f.csv:1: header = \"0,1\""));
}

TEST_F(PathFileTest, CsvWithBothColumnPairsOrADuplicateColumnIsRejected) {
  EXPECT_PRED2(Contains, ErrorOf([] { ParsePathCsv("x_m,y_m,lat_deg,lon_deg\n", "f.csv"); }),
               std::string("both x_m,y_m and lat_deg,lon_deg"));
  EXPECT_PRED2(Contains, ErrorOf([] { ParsePathCsv("x_m,y_m,x_m\n", "f.csv"); }),
               std::string("column x_m appears twice"));
}

TEST_F(PathFileTest, FewerThanTwoDistinctPointsIsRejected) {
  EXPECT_PRED2(Contains, ErrorOf([] { ParsePathCsv("x_m,y_m\n3,4\n3,4\n3,4\n", "f.csv"); }),
               std::string("f.csv: points = 1: a path needs at least 2 distinct points (3 read)"));
  EXPECT_PRED2(Contains, ErrorOf([] { ParsePathCsv("x_m,y_m\n", "f.csv"); }),
               std::string("f.csv: points = 0"));
  EXPECT_PRED2(Contains, ErrorOf([] {
                 ParsePathGeoJson(R"({"type":"LineString","coordinates":[[127,37.5]]})", "g");
               }),
               std::string("g: points = 1"));
}

TEST_F(PathFileTest, LatitudeOutOfRangeIsRejected) {
  EXPECT_PRED2(Contains,
               ErrorOf([] { ParsePathCsv("lat_deg,lon_deg\n37.5,127\n95.0,127\n", "f.csv"); }),
               std::string("f.csv:3: lat_deg = \"95.0\": latitude must be in [-90, 90]"));
  EXPECT_PRED2(Contains,
               ErrorOf([] { ParsePathCsv("lat_deg,lon_deg\n37.5,127\n37.5,190\n", "f.csv"); }),
               std::string("f.csv:3: lon_deg = \"190\": longitude must be in [-180, 180]"));
  EXPECT_PRED2(Contains, ErrorOf([] {
                 ParsePathGeoJson(R"({"type":"LineString","coordinates":[[127,37.5],[127,-91.5]]})",
                                  "g.json");
               }),
               std::string("g.json: /coordinates/1/1 = -91.5: latitude must be in [-90, 90]"));
}

TEST_F(PathFileTest, UnknownExtensionAndUnopenableFileAreRejected) {
  EXPECT_PRED2(Contains, ErrorOf([&] { LoadPathFile(Write("path.txt", "x_m,y_m\n0,0\n1,0\n")); }),
               std::string("unknown extension \".txt\""));
  const std::string missing = (dir_ / "missing.csv").string();
  const std::string msg = ErrorOf([&] { LoadPathFile(missing); });
  EXPECT_PRED2(Contains, msg, fmt::format("path.file = \"{}\"", missing));
  EXPECT_PRED2(Contains, msg, std::string("cannot be opened"));
  fs::create_directory(dir_ / "sub.geojson");
  EXPECT_PRED2(Contains, ErrorOf([&] { LoadPathFile((dir_ / "sub.geojson").string()); }),
               std::string("is a directory"));
}

TEST_F(PathFileTest, JsonSyntaxErrorGivesTheBytePosition) {
  const std::string file = Write("bad.geojson", R"({"type": "Feature", "geometry": })");
  const std::string msg = ErrorOf([&] { LoadPathFile(file); });
  EXPECT_PRED2(Contains, msg, std::string("bad.geojson: byte 33: JSON syntax error"));
}

TEST_F(PathFileTest, GeometryOtherThanLineStringIsRejectedWithItsPointer) {
  EXPECT_PRED2(
      Contains, ErrorOf([] {
        ParsePathGeoJson(
            R"({"type":"Feature","geometry":{"type":"Point","coordinates":[127,37.5]}})", "g.json");
      }),
      std::string("g.json: /geometry/type = \"Point\": geometry type must be \"LineString\""));
  EXPECT_PRED2(Contains, ErrorOf([] {
                 ParsePathGeoJson(R"({"type":"Polygon","coordinates":[]})", "g.json");
               }),
               std::string("g.json: /type = \"Polygon\""));
  const std::string msg = ErrorOf([] {
    ParsePathGeoJson(R"({"type":"FeatureCollection","features":[
        {"type":"Feature","geometry":{"type":"Point","coordinates":[127,37.5]}},
        {"type":"Feature","geometry":{"type":"MultiLineString","coordinates":[]}}]})",
                     "g.json");
  });
  EXPECT_PRED2(Contains, msg, std::string("g.json: /features = 2 features"));
  EXPECT_PRED2(Contains, msg, std::string("geometry types found: Point, MultiLineString"));
  EXPECT_PRED2(Contains,
               ErrorOf([] { ParsePathGeoJson(R"({"type":"Feature","geometry":null})", "g.json"); }),
               std::string("g.json: /geometry = null"));
}

TEST_F(PathFileTest, GeoJsonBadCoordinatesNameTheirPointer) {
  EXPECT_PRED2(Contains, ErrorOf([] {
                 ParsePathGeoJson(R"({"type":"Feature","geometry":{"type":"LineString",
                    "coordinates":[[127,37.5],[127,"x"]]}})",
                                  "g.json");
               }),
               std::string("g.json: /geometry/coordinates/1/1 = \"x\": not a number"));
  EXPECT_PRED2(Contains, ErrorOf([] {
                 ParsePathGeoJson(R"({"type":"LineString","coordinates":[[127,37.5],[127]]})",
                                  "g.json");
               }),
               std::string("g.json: /coordinates/1 = [127]"));
  EXPECT_PRED2(Contains, ErrorOf([] { ParsePathGeoJson(R"({"type":"LineString"})", "g.json"); }),
               std::string("g.json: /coordinates = (absent)"));
}

TEST_F(PathFileTest, BadOptionsAreRejected) {
  PathFileOptions options;
  options.corner_radius_m = -1.0;
  EXPECT_PRED2(Contains, ErrorOf([&] { ParsePathCsv("x_m,y_m\n0,0\n1,0\n", "f.csv", options); }),
               std::string("path_file.corner_radius_m = -1"));
  options.corner_radius_m = 0.0;
  options.origin = Geodetic{137.5, 127.0, 0.0};
  EXPECT_PRED2(Contains, ErrorOf([&] { ParsePathCsv("x_m,y_m\n0,0\n1,0\n", "f.csv", options); }),
               std::string("path_file.origin.lat_deg = 137.5"));
}

TEST_F(PathFileTest, ReversalWithRoundedCornersNamesTheFileAndPoint) {
  PathFileOptions options;
  options.corner_radius_m = 2.0;
  const std::string text = "x_m,y_m\n0,0\n10,0\n5,0\n";
  EXPECT_PRED2(Contains, ErrorOf([&] { ParsePathCsv(text, "f.csv", options); }),
               std::string("f.csv: polyline[1] = (10, 0)"));
  EXPECT_NO_THROW(ParsePathCsv(text, "f.csv"));  // sharp corners: a heading jump of pi
}

TEST_F(PathFileTest, WritePathCsvRejectsBadArguments) {
  EXPECT_PRED2(Contains,
               ErrorOf([&] { WritePathCsv(MakeTest2Path(), (dir_ / "a.csv").string(), 0.0); }),
               std::string("write_path_csv.spacing_m = 0"));
  EXPECT_PRED2(Contains, ErrorOf([&] { WritePathCsv(Path{}, (dir_ / "a.csv").string()); }),
               std::string("write_path_csv.path"));
  EXPECT_PRED2(Contains,
               ErrorOf([&] { WritePathCsv(MakeTest2Path(), (dir_ / "no/such/a.csv").string()); }),
               std::string("cannot be opened for writing"));
}

// ---- Fillets ----

TEST(FilletTest, LShapeGetsAQuarterArcOfTheRadius) {
  constexpr double kL = 20.0;
  constexpr double kR = 5.0;
  const std::vector<Waypoint> pts = {{0.0, 0.0}, {kL, 0.0}, {kL, kL}};
  const Path path = MakeFilletedPolyline(pts, kR);
  ASSERT_EQ(path.segments().size(), 3u);
  const Segment& arc = path.segments()[1];
  EXPECT_EQ(arc.kind, SegmentKind::kArc);
  EXPECT_NEAR(arc.radius_m, kR, kGeomTolM);
  EXPECT_EQ(arc.direction, 1);
  EXPECT_NEAR(arc.length_m, kR * kPi / 2.0, kGeomTolM);
  EXPECT_NEAR(arc.centre_x_m, kL - kR, kGeomTolM);
  EXPECT_NEAR(arc.centre_y_m, kR, kGeomTolM);
  EXPECT_NEAR(path.At(arc.s0_m + arc.length_m / 2.0).curvature_per_m, 1.0 / kR, kGeomTolM);
  EXPECT_NEAR(path.segments()[0].length_m, kL - kR, kGeomTolM);
  EXPECT_NEAR(path.length_m(), 2.0 * (kL - kR) + kR * kPi / 2.0, kGeomTolM);
  EXPECT_NEAR(path.End().x_m, kL, kGeomTolM);
  EXPECT_NEAR(path.End().y_m, kL, kGeomTolM);
  EXPECT_NEAR(path.End().heading_rad, kPi / 2.0, kAngleTolRad);
  ExpectContinuous(path);
}

TEST(FilletTest, RightTurnHasNegativeCurvature) {
  const std::vector<Waypoint> pts = {{0.0, 0.0}, {0.0, 20.0}, {20.0, 20.0}};
  const Path path = MakeFilletedPolyline(pts, 4.0);
  ASSERT_EQ(path.segments().size(), 3u);
  EXPECT_EQ(path.segments()[1].direction, -1);
  EXPECT_NEAR(path.At(18.0).curvature_per_m, -0.25, kGeomTolM);
  ExpectContinuous(path);
}

TEST(FilletTest, RadiusIsClampedToHalfOfAShortPiece) {
  // Tangent distance for R = 5 at 90 deg is 5 m; the pieces are 4 m, so t = 2 m and R' = 2 m.
  const std::vector<Waypoint> pts = {{0.0, 0.0}, {4.0, 0.0}, {4.0, 4.0}};
  const Path path = MakeFilletedPolyline(pts, 5.0);
  ASSERT_EQ(path.segments().size(), 3u);
  EXPECT_NEAR(path.segments()[0].length_m, 2.0, kGeomTolM);
  EXPECT_NEAR(path.segments()[1].radius_m, 2.0, kGeomTolM);
  EXPECT_NEAR(path.segments()[2].length_m, 2.0, kGeomTolM);
  EXPECT_NEAR(path.length_m(), 4.0 + kPi, kGeomTolM);
  ExpectContinuous(path);
}

TEST(FilletTest, TwoClampedCornersOnAShortPieceMeetWithoutALine) {
  // A 2 m jog: both corners get t = 1 m, R' = 1 m, and the 2 m piece is used up by the arcs.
  const std::vector<Waypoint> pts = {{0.0, 0.0}, {10.0, 0.0}, {10.0, 2.0}, {20.0, 2.0}};
  const Path path = MakeFilletedPolyline(pts, 5.0);
  ASSERT_EQ(path.segments().size(), 4u);
  EXPECT_EQ(path.segments()[1].kind, SegmentKind::kArc);
  EXPECT_EQ(path.segments()[2].kind, SegmentKind::kArc);
  EXPECT_EQ(path.segments()[1].direction, 1);
  EXPECT_EQ(path.segments()[2].direction, -1);
  EXPECT_NEAR(path.segments()[1].radius_m, 1.0, kGeomTolM);
  EXPECT_NEAR(path.length_m(), 18.0 + kPi, kGeomTolM);
  EXPECT_NEAR(path.End().y_m, 2.0, kGeomTolM);
  ExpectContinuous(path);
}

TEST(FilletTest, CollinearAndRepeatedPointsAreMerged) {
  const std::vector<Waypoint> straight = {
      {0.0, 0.0}, {5.0, 0.0}, {10.0, 0.0}, {10.0, 0.0}, {20.0, 0.0}};
  const Path line = MakeFilletedPolyline(straight, 3.0);
  ASSERT_EQ(line.segments().size(), 1u);
  EXPECT_NEAR(line.length_m(), 20.0, kGeomTolM);

  // The middle point does not shorten the first piece: t = 4 m / 2, not 2 m / 2.
  const std::vector<Waypoint> ell = {{0.0, 0.0}, {2.0, 0.0}, {4.0, 0.0}, {4.0, 10.0}};
  const Path path = MakeFilletedPolyline(ell, 3.0);
  ASSERT_EQ(path.segments().size(), 3u);
  EXPECT_NEAR(path.segments()[1].radius_m, 2.0, kGeomTolM);
  EXPECT_NEAR(path.segments()[0].length_m, 2.0, kGeomTolM);
  ExpectContinuous(path);
}

TEST(FilletTest, ZeroRadiusIsThePlainPolyline) {
  const std::vector<Waypoint> pts = {{0.0, 0.0}, {10.0, 0.0}, {10.0, 0.0}, {10.0, 10.0}};
  const Path path = MakeFilletedPolyline(pts, 0.0);
  ASSERT_EQ(path.segments().size(), 2u);
  EXPECT_EQ(path.segments()[0].kind, SegmentKind::kLine);
  EXPECT_EQ(path.segments()[1].kind, SegmentKind::kLine);
  EXPECT_NEAR(path.length_m(), 20.0, kGeomTolM);
}

TEST(FilletTest, RandomPolylinesAreContinuousAndEndAtTheLastPoint) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> step_m(0.5, 30.0);
  std::uniform_real_distribution<double> turn_rad(-3.0, 3.0);  // up to 172 deg
  std::uniform_real_distribution<double> radius_m(0.5, 12.0);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<Waypoint> pts = {{1000.0, -2000.0}};
    double heading = turn_rad(rng);
    for (int i = 0; i < 40; ++i) {
      const double d = step_m(rng);
      pts.push_back(
          {pts.back().x_m + d * std::cos(heading), pts.back().y_m + d * std::sin(heading)});
      heading += turn_rad(rng);
    }
    const double r = radius_m(rng);
    const Path path = MakeFilletedPolyline(pts, r);
    ExpectContinuous(path);
    EXPECT_NEAR(path.End().x_m, pts.back().x_m, kGeomTolM);
    EXPECT_NEAR(path.End().y_m, pts.back().y_m, kGeomTolM);
    EXPECT_NEAR(path.Start().x_m, pts.front().x_m, kGeomTolM);
    for (const Segment& seg : path.segments()) {
      if (seg.kind == SegmentKind::kArc) {
        EXPECT_LE(seg.radius_m, r * (1.0 + 1e-12));
      }
    }
  }
}

TEST_F(PathFileTest, CornerRadiusOptionRoundsALoadedPath) {
  PathFileOptions options;
  options.corner_radius_m = 5.0;
  const LoadedPath loaded = LoadPathFile(Write("ell.csv", "x_m,y_m\n0,0\n20,0\n20,20\n"), options);
  ASSERT_EQ(loaded.path.segments().size(), 3u);
  EXPECT_NEAR(loaded.path.length_m(), 30.0 + 2.5 * kPi, kGeomTolM);
}

}  // namespace
}  // namespace ehsteer::guidance
