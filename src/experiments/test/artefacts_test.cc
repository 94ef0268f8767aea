#include "experiments/artefacts.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>

namespace ehsteer::experiments {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// Values where fixed-point text goes wrong if it is not correctly rounded or drops a sign:
// exact binary ties at 1, 3 and 4 decimals, negative zero and values that round to it, the
// non-finite ones, the largest and smallest doubles.
const std::vector<double> kAwkward = {0.0,     -0.0,    0.125,    -0.125,   0.0625,  2.5,     12.25,
                                      0.00005, -0.00005, -0.0004, 0.00015, 1356.45, 1356.55, 0.05,
                                      kNan,    -kNan,   kInf,     -kInf,    1e300,   -1.7976931348623157e308,
                                      5e-324,  -5e-324, 999.99995, 9.95,    0.25,    0.75,    -0.25,
                                      0.03125, -0.03125, 1.00005, 0x1p40 / 1e4, 0x1p40 / 1e3, -0x1p40 / 10.0,
                                      0x1p40,  0x1p53,  0x1p53 + 2.0, 1e15 + 0.5};

// A series of `rows` rows (field columns too): the awkward values first, then seeded random
// values over 14 decades of both signs.
sim::SimSeries Series(std::size_t rows) {
  sim::SimSeries s;
  std::mt19937_64 rng(20261220);
  std::uniform_real_distribution<double> mantissa(-1.0, 1.0);
  std::uniform_int_distribution<int> decade(-6, 7);
  std::uniform_int_distribution<int> ties(-2000000, 2000000);
  std::uniform_int_distribution<int> decimals(0, 4);
  std::uniform_int_distribution<int> ulps(-3, 3);
  std::size_t k = 0;
  auto next = [&]() -> double {
    const std::size_t j = k++;
    if (j < kAwkward.size()) return kAwkward[j];
    if (j % 3 != 0) return mantissa(rng) * std::pow(10.0, decade(rng));
    // Within a few ulps of a decimal tie (n + 1/2) 10^-d: the fast path must hand these over.
    double v = (ties(rng) + 0.5) / std::pow(10.0, decimals(rng));
    for (int u = ulps(rng); u != 0; u += u > 0 ? -1 : 1) v = std::nextafter(v, u > 0 ? kInf : -kInf);
    return v;
  };
  for (std::size_t i = 0; i < rows; ++i) {
    for (auto* c : {&s.t_s, &s.target_deg, &s.measured_deg, &s.angle_deg, &s.setpoint, &s.spool, &s.p_a_bar,
                    &s.p_b_bar, &s.p_pump_bar, &s.load_n, &s.ehpv_flow_lpm, &s.column_deg, &s.deflection_deg,
                    &s.motor_torque_nm, &s.x_m, &s.y_m, &s.yaw_deg, &s.tracker_lateral_m, &s.p_ls_bar,
                    &s.pump_flow_lpm}) {
      c->push_back(next());
    }
  }
  return s;
}

// The row as the CSV was written before CsvRowWriter: fmt, column by column.
std::string FmtRow(const sim::SimSeries& s, std::size_t i, bool field, const std::vector<double>& tracking_m) {
  std::string row = fmt::format(
      "{:.3f},{:.4f},{:.4f},{:.4f},{:.1f},{:.4f},{:.3f},{:.3f},{:.3f},{:.1f},{:.3f},{:.3f},{:.3f},{:.4f}", s.t_s[i],
      s.target_deg[i], s.measured_deg[i], s.angle_deg[i], s.setpoint[i], s.spool[i], s.p_a_bar[i], s.p_b_bar[i],
      s.p_pump_bar[i], s.load_n[i], s.ehpv_flow_lpm[i], s.column_deg[i], s.deflection_deg[i], s.motor_torque_nm[i]);
  if (field) {
    row += fmt::format(",{:.4f},{:.4f},{:.3f},{:.4f}", s.x_m[i], s.y_m[i], s.yaw_deg[i], s.tracker_lateral_m[i]);
    if (tracking_m.size() == s.t_s.size()) row += fmt::format(",{:.4f}", tracking_m[i]);
  }
  return row + fmt::format(",{:.3f},{:.3f}\n", s.p_ls_bar[i], s.pump_flow_lpm[i]);
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(CsvRowWriter, WritesTheBytesFmtWroteForEveryColumnAndAwkwardValue) {
  // 20 000 rows: several times the writer's buffer, so its flushes are crossed too.
  const sim::SimSeries s = Series(20000);
  std::vector<double> tracking(s.t_s.size());
  for (std::size_t i = 0; i < tracking.size(); ++i) tracking[i] = s.y_m[i] - 0.5 * s.x_m[i];
  for (const bool field : {false, true}) {
    for (const bool with_tracking : {false, true}) {
      const std::vector<double> tr = with_tracking ? tracking : std::vector<double>{};
      std::ostringstream got;
      CsvRowWriter writer(got);
      std::string want;
      for (std::size_t i = 0; i < s.t_s.size(); ++i) {
        writer.Row(s, i, field, tr);
        want += FmtRow(s, i, field, tr);
      }
      writer.Flush();
      ASSERT_EQ(got.str(), want) << "field " << field << ", tracking " << with_tracking;
    }
  }
}

TEST(CsvRowWriter, FitsARowOfTheWidestValues) {
  sim::SimSeries s = Series(1);
  for (auto* c : {&s.t_s, &s.target_deg, &s.measured_deg, &s.angle_deg, &s.setpoint, &s.spool, &s.p_a_bar,
                  &s.p_b_bar, &s.p_pump_bar, &s.load_n, &s.ehpv_flow_lpm, &s.column_deg, &s.deflection_deg,
                  &s.motor_torque_nm, &s.x_m, &s.y_m, &s.yaw_deg, &s.tracker_lateral_m, &s.p_ls_bar,
                  &s.pump_flow_lpm}) {
    c->front() = -std::numeric_limits<double>::max();
  }
  const std::vector<double> tracking = {-std::numeric_limits<double>::max()};
  std::ostringstream got;
  CsvRowWriter writer(got);
  for (int i = 0; i < 40; ++i) writer.Row(s, 0, true, tracking);
  writer.Flush();
  std::string want;
  for (int i = 0; i < 40; ++i) want += FmtRow(s, 0, true, tracking);
  EXPECT_EQ(got.str(), want);
}

TEST(RunStream, StreamedCsvEqualsTheWholeRunsCsv) {
  const auto dir = std::filesystem::temp_directory_path() / "ehsteer_artefacts_test";
  std::filesystem::create_directories(dir);
  sim::SimSeries s = Series(9000);
  for (auto* c : {&s.x_m, &s.y_m, &s.yaw_deg, &s.tracker_lateral_m}) c->clear();  // a run without a field
  for (std::size_t i = 0; i < s.t_s.size(); ++i) {  // finite rows: a non-finite one is a divergence
    s.t_s[i] = 0.01 * static_cast<double>(i);
    if (!std::isfinite(s.load_n[i])) s.load_n[i] = 1.0;
    if (!std::isfinite(s.measured_deg[i])) s.measured_deg[i] = -1.0;
    if (!std::isfinite(s.target_deg[i])) s.target_deg[i] = 2.0;
  }
  const std::string whole = (dir / "whole.csv").string();
  const std::string streamed = (dir / "streamed.csv").string();
  WriteRunCsv(whole, s, {});
  {
    RunStream stream(streamed, "", 1, 0.0, false, false);
    // In chunks, as RunSimulation hands them over.
    for (std::size_t from = 0; from < s.t_s.size(); from += sim::kSeriesChunkRows) {
      sim::SimSeries chunk;
      const std::size_t to = std::min(s.t_s.size(), from + sim::kSeriesChunkRows);
      for (std::size_t i = from; i < to; ++i) {
        for (auto [dst, src] : {std::pair{&chunk.t_s, &s.t_s}, {&chunk.target_deg, &s.target_deg},
                                {&chunk.measured_deg, &s.measured_deg}, {&chunk.angle_deg, &s.angle_deg},
                                {&chunk.setpoint, &s.setpoint}, {&chunk.spool, &s.spool},
                                {&chunk.p_a_bar, &s.p_a_bar}, {&chunk.p_b_bar, &s.p_b_bar},
                                {&chunk.p_pump_bar, &s.p_pump_bar}, {&chunk.load_n, &s.load_n},
                                {&chunk.ehpv_flow_lpm, &s.ehpv_flow_lpm}, {&chunk.column_deg, &s.column_deg},
                                {&chunk.deflection_deg, &s.deflection_deg},
                                {&chunk.motor_torque_nm, &s.motor_torque_nm}, {&chunk.p_ls_bar, &s.p_ls_bar},
                                {&chunk.pump_flow_lpm, &s.pump_flow_lpm}}) {
          dst->push_back((*src)[i]);
        }
      }
      stream.OnRows(chunk);
    }
    stream.Finish();
  }
  const std::string text = ReadFile(whole);
  EXPECT_EQ(ReadFile(streamed), text);
  std::string want = "time_s";
  for (const auto& name : CsvColumnNames(false, false)) want += name == "time_s" ? "" : "," + name;
  want += "\n";
  for (std::size_t i = 0; i < s.t_s.size(); ++i) want += FmtRow(s, i, false, {});
  EXPECT_EQ(text, want);
  std::filesystem::remove_all(dir);
}

// A field run's plot copy: per bucket the minimum at its first time and the maximum at its last,
// for every column, the field and tracking columns too; a short last bucket counts.
TEST(WriteDecimatedRunCsv, KeepsEachBucketsEnvelopeOfEveryColumnAFieldRunHas) {
  sim::SimSeries s;
  const std::size_t n = 10;
  s.Reserve(n, /*field=*/true);
  std::vector<double> tracking;
  for (std::size_t i = 0; i < n; ++i) {
    const double v = (i % 2 == 0 ? 1.0 : -1.0) * static_cast<double>(i);  // 0 -1 2 -3 ...
    s.t_s.push_back(0.01 * static_cast<double>(i));
    for (auto* c : {&s.target_deg, &s.measured_deg, &s.angle_deg, &s.setpoint, &s.spool, &s.p_a_bar, &s.p_b_bar,
                    &s.p_pump_bar, &s.load_n, &s.ehpv_flow_lpm, &s.column_deg, &s.deflection_deg,
                    &s.motor_torque_nm, &s.p_ls_bar, &s.pump_flow_lpm, &s.x_m, &s.y_m, &s.yaw_deg,
                    &s.tracker_lateral_m}) {
      c->push_back(v);
    }
    tracking.push_back(-v);
  }
  const auto path = std::filesystem::path(::testing::TempDir()) /
                    fmt::format("ehsteer-decimated-{}.csv", std::random_device{}());
  WriteDecimatedRunCsv(path.string(), s, tracking, 4);  // buckets 0-3, 4-7, 8-9
  std::ifstream in(path);
  std::string header, line;
  std::getline(in, header);
  EXPECT_NE(header.find("tracking_error_m"), std::string::npos);
  EXPECT_NE(header.find("x_m"), std::string::npos);
  std::vector<std::string> rows;
  while (std::getline(in, line)) rows.push_back(line);
  ASSERT_EQ(rows.size(), 6U);
  // Bucket 0-3: values 0 -1 2 -3 -> min -3 at t 0.00, max 2 at t 0.03; tracking min -2, max 3.
  EXPECT_EQ(rows[0].substr(0, 13), "0.000,-3.0000");
  EXPECT_EQ(rows[1].substr(0, 12), "0.030,2.0000");
  EXPECT_NE(rows[0].find(",-2.0000,"), std::string::npos) << rows[0];  // tracking minimum
  EXPECT_NE(rows[1].find(",3.0000,"), std::string::npos) << rows[1];   // tracking maximum
  // The short last bucket 8-9: 8 -9 -> min -9 at t 0.08, max 8 at t 0.09.
  EXPECT_EQ(rows[4].substr(0, 13), "0.080,-9.0000");
  EXPECT_EQ(rows[5].substr(0, 12), "0.090,8.0000");
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace ehsteer::experiments
