// Parameter sweeps (sweep.h): grid expansion, sharding, bad grids, and a small real sweep.
#include "experiments/sweep.h"

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <unistd.h>

#include "common/error.h"

namespace ehsteer::experiments {
namespace {

std::string Thesis(const std::string& name) {
  return std::string(EHSTEER_SOURCE_DIR) + "/scenarios/thesis/" + name + ".toml";
}

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(SweepTest, GridAxesParse) {
  const auto a = ParseGridAxis("oil.temperature_c=20, 40,80");
  EXPECT_EQ(a.key, "oil.temperature_c");
  EXPECT_EQ(a.values, (std::vector<std::string>{"20", "40", "80"}));
  const auto b = ParseGridAxis("tracker.law=\"chained_form\",\"a,b\"");
  EXPECT_EQ(b.values, (std::vector<std::string>{"\"chained_form\"", "\"a,b\""}));
  EXPECT_NE(ErrorOf([] { ParseGridAxis("oil.temperature_c"); }).find("oil.temperature_c"), std::string::npos);
  EXPECT_NE(ErrorOf([] { ParseGridAxis("=1,2"); }), "");
  const auto empty = ErrorOf([] { ParseGridAxis("pump_flow_lpm=9.5,,21"); });
  EXPECT_NE(empty.find("pump_flow_lpm"), std::string::npos) << empty;
  const auto twice = ErrorOf([] { ParseGridAxis("pump_flow_lpm=9.5,9.5"); });
  EXPECT_NE(twice.find("9.5"), std::string::npos) << twice;
}

TEST(SweepTest, GridPointsAreTheCartesianProductLastAxisFastest) {
  const std::vector<SweepAxis> axes = {{"a", {"1", "2"}}, {"b", {"x", "y", "z"}}};
  ASSERT_EQ(GridSize(axes), 6u);
  EXPECT_EQ(GridPoint(axes, 0), (std::vector<std::string>{"a=1", "b=x"}));
  EXPECT_EQ(GridPoint(axes, 2), (std::vector<std::string>{"a=1", "b=z"}));
  EXPECT_EQ(GridPoint(axes, 3), (std::vector<std::string>{"a=2", "b=x"}));
  EXPECT_EQ(GridPoint(axes, 5), (std::vector<std::string>{"a=2", "b=z"}));
  std::set<std::vector<std::string>> all;
  for (std::size_t i = 0; i < 6; ++i) all.insert(GridPoint(axes, i));
  EXPECT_EQ(all.size(), 6u);
  EXPECT_EQ(GridSize({}), 0u);
  const std::vector<SweepAxis> huge(7, SweepAxis{"k", std::vector<std::string>(10, "1")});
  EXPECT_THROW(GridSize(huge), ConfigError);
}

TEST(SweepTest, ShardsRunEveryIndexExactlyOnce) {
  for (std::size_t n : {1u, 2u, 3u, 7u, 20u}) {
    std::multiset<std::size_t> seen;
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t k : ShardIndices(12, {i, n})) {
        EXPECT_EQ(k % n, i);
        seen.insert(k);
      }
    }
    ASSERT_EQ(seen.size(), 12u) << n;
    for (std::size_t k = 0; k < 12; ++k) EXPECT_EQ(seen.count(k), 1u) << n << " " << k;
  }
  EXPECT_EQ(ParseShard("3/8").index, 3u);
  EXPECT_EQ(ParseShard("3/8").count, 8u);
  for (const char* bad : {"8/8", "-1/4", "1", "a/4", "1/0", "1.5/4"}) {
    const auto e = ErrorOf([bad] { ParseShard(bad); });
    EXPECT_NE(e.find("--shard"), std::string::npos) << bad;
    EXPECT_NE(e.find(bad), std::string::npos) << e;
  }
}

TEST(SweepTest, BadGridsNameTheKeyAndTheValue) {
  const Scenario s = LoadScenario(Thesis("hil-sine-p-dt-db-sf"));
  auto e = ErrorOf([&] { ValidateGrid(s, {ParseGridAxis("oil.temperature_c=20,500")}); });
  EXPECT_NE(e.find("oil.temperature_c"), std::string::npos) << e;
  EXPECT_NE(e.find("500"), std::string::npos) << e;
  e = ErrorOf([&] { ValidateGrid(s, {ParseGridAxis("oil.temprature_c=20")}); });
  EXPECT_NE(e.find("oil.temprature_c"), std::string::npos) << e;
  e = ErrorOf([&] { ValidateGrid(s, {ParseGridAxis("pump_flow_lpm=fast")}); });
  EXPECT_NE(e.find("fast"), std::string::npos) << e;
  e = ErrorOf([&] { ValidateGrid(s, {ParseGridAxis("pump_flow_lpm=9"), ParseGridAxis("pump_flow_lpm=10")}); });
  EXPECT_NE(e.find("pump_flow_lpm"), std::string::npos) << e;
  EXPECT_NE(ErrorOf([&] { ValidateGrid(s, {}); }), "");
}

TEST(SweepTest, ASmallRealSweepWritesOneRowPerRunWithItsMetrics) {
  Scenario s = LoadScenario(Thesis("hil-sine-p-dt-db-sf"));
  ApplySettings(s, {"duration_s=6", "controller.tau_dt_s=0.3"});
  const std::string out = ::testing::TempDir() + "/ehsteer-sweep-test-" + std::to_string(::getpid());
  std::filesystem::remove_all(out);
  SweepOptions o;
  o.axes = {ParseGridAxis("pump_flow_lpm=6,19.3"), ParseGridAxis("controller.dead_band=false,true")};
  o.jobs = 2;
  o.out_dir = out;
  o.plots = false;
  std::size_t calls = 0;
  o.progress = [&](std::size_t done, std::size_t total, const nlohmann::json&) {
    ++calls;
    EXPECT_LE(done, total);
  };
  const SweepResult r = RunSweep(s, o);
  ASSERT_EQ(r.rows.size(), 4u);
  EXPECT_EQ(calls, 4u);
  EXPECT_DOUBLE_EQ(r.tau_dt_s, 0.3);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(r.rows[i]["index"], i);
    EXPECT_EQ(r.rows[i]["error"], "") << r.rows[i]["error"];
    EXPECT_TRUE(r.rows[i]["metrics"]["rms_angle_error_deg"].is_number());
  }
  // The settings took effect: each axis changes the error.
  const auto rms = [&](std::size_t i) { return r.rows[i]["metrics"]["rms_angle_error_deg"].get<double>(); };
  EXPECT_NE(rms(2), rms(3));
  EXPECT_NE(rms(1), rms(3));
  std::ifstream f(r.csv_path);
  std::string header, line;
  std::getline(f, header);
  EXPECT_EQ(header.rfind("index,pump_flow_lpm,controller.dead_band,tau_dt_s,", 0), 0u) << header;
  EXPECT_NE(header.find("rms_angle_error_deg"), std::string::npos);
  int lines = 0;
  while (std::getline(f, line)) {
    ++lines;
    if (lines == 2) {
      EXPECT_EQ(line.rfind("1,6,true,0.3,", 0), 0u) << line;
    }
  }
  EXPECT_EQ(lines, 4);
  // A shard runs its part only, into its own CSV.
  o.shard = {1, 3};
  const SweepResult sh = RunSweep(s, o);
  ASSERT_EQ(sh.rows.size(), 1u);
  EXPECT_EQ(sh.rows[0]["index"], 1u);
  EXPECT_NE(sh.csv_path.find("sweep-shard-1-of-3.csv"), std::string::npos);
  EXPECT_DOUBLE_EQ(sh.rows[0]["metrics"]["rms_angle_error_deg"].get<double>(),
                   r.rows[1]["metrics"]["rms_angle_error_deg"].get<double>());
}

}  // namespace
}  // namespace ehsteer::experiments
