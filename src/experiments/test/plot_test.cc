#include "experiments/plot.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <unistd.h>

#include "common/error.h"

namespace ehsteer::experiments {
namespace {

namespace fs = std::filesystem;

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

class PlotTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::path(::testing::TempDir()) / ("ehsteer_plot_test_" + std::to_string(::getpid())) / info->name();
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    csv_ = (dir_ / "run.csv").string();
    std::ofstream out(csv_);
    out << "time_s,target_deg,angle_deg,p_a_bar,x_m,y_m\n";
    for (int i = 0; i <= 100; ++i) {
      const double t = 0.02 * i;
      out << t << "," << (t >= 0.5 ? 10.0 : 0.0) << "," << (t >= 0.7 ? 9.0 : 0.0) << ","
          << 20.0 + i * 0.1 << "," << i * 0.05 << "," << 0.001 * i * i << "\n";
    }
  }

  PlotSpec TwoPanelSpec(const std::string& output_name) const {
    PlotSpec spec;
    spec.csv_path = csv_;
    spec.title = "Zero-load step";
    spec.panels = {
        PlotPanel{"Steered angle",
                  "angle (deg)",
                  {Line{"target", "target_deg"}, Line{"measured", "angle_deg", "x1y1", "lines lw 2"}}},
        PlotPanel{"Chamber pressure", "p (bar)", {Line{"p_A", "p_a_bar", "x1y2"}}, "p right (bar)"},
    };
    spec.output_path = (dir_ / output_name).string();
    return spec;
  }

  fs::path dir_;
  std::string csv_;
};

#define EHSTEER_REQUIRE_GNUPLOT()                                                          \
  do {                                                                                     \
    if (!GnuplotAvailable()) {                                                             \
      GTEST_SKIP() << "gnuplot is not on PATH; install gnuplot-nox to run the plot tests"; \
    }                                                                                      \
  } while (false)

TEST_F(PlotTest, RenderPlotWritesSvgAndTheScriptThatDrewIt) {
  EHSTEER_REQUIRE_GNUPLOT();
  const PlotSpec spec = TwoPanelSpec("step.svg");
  RenderPlot(spec);
  ASSERT_TRUE(fs::exists(spec.output_path));
  EXPECT_NE(ReadFile(spec.output_path).find("<svg"), std::string::npos);
  const std::string script = ReadFile(spec.output_path + ".gp");
  EXPECT_NE(script.find("set multiplot layout 2,1"), std::string::npos);
  EXPECT_NE(script.find("skip 1 using 1:3"), std::string::npos);
}

TEST_F(PlotTest, RenderPlotChoosesPngByExtension) {
  EHSTEER_REQUIRE_GNUPLOT();
  const PlotSpec spec = TwoPanelSpec("step.png");
  RenderPlot(spec);
  EXPECT_EQ(ReadFile(spec.output_path).substr(0, 4), "\x89PNG");
}

TEST_F(PlotTest, TitlesWithQuotesAndBackslashesRender) {
  EHSTEER_REQUIRE_GNUPLOT();
  PlotSpec spec = TwoPanelSpec("quotes.svg");
  spec.title = R"(the "P+DT" run \ <ablation>)";
  RenderPlot(spec);
  // The title arrives intact: quotes and backslash literal, '<' escaped by gnuplot's SVG writer.
  EXPECT_NE(ReadFile(spec.output_path).find(R"(the "P+DT" run \ &lt;ablation>)"),
            std::string::npos);
}

TEST_F(PlotTest, PlotXYWritesSvgWithEqualAxes) {
  EHSTEER_REQUIRE_GNUPLOT();
  XYPlotSpec spec;
  spec.csv_path = csv_;
  spec.title = "Path";
  spec.lines = {XYLine{"tractor", "x_m", "y_m"}};
  spec.output_path = (dir_ / "path.svg").string();
  PlotXY(spec);
  EXPECT_NE(ReadFile(spec.output_path).find("<svg"), std::string::npos);
  EXPECT_NE(ReadFile(spec.output_path + ".gp").find("set size ratio -1"), std::string::npos);
}

TEST_F(PlotTest, RenderBarChartWritesSvg) {
  EHSTEER_REQUIRE_GNUPLOT();
  const std::string output = (dir_ / "rms.svg").string();
  RenderBarChart("RMS steered-angle error", "RMS (deg)", {"P", "P+DT", "P+DT+DB+SF"},
                 {"EPS", "EHPV"}, {{0.9, 0.7}, {0.6, std::nan("")}, {0.3, 0.2}}, output);
  EXPECT_NE(ReadFile(output).find("<svg"), std::string::npos);
}

TEST_F(PlotTest, BarChartWithErrorsDrawsWhiskersFromValueErrorPairs) {
  const std::string script = BuildBarChartScript("t", "y", {"a", "b"}, {"EPS", "EHPV"},
                                                 {{1.0, 2.0}, {3.0, std::nan("")}}, "/tmp/x.svg",
                                                 {{0.1, 0.2}, {0.3, 0.4}});
  EXPECT_NE(script.find("set style histogram errorbars"), std::string::npos) << script;
  EXPECT_NE(script.find("\"a\" 1 0.1 2 0.2\n"), std::string::npos) << script;
  EXPECT_NE(script.find("\"b\" 3 0.3 ? 0\n"), std::string::npos) << script;  // no bar, no whisker
  EXPECT_NE(script.find("using 2:3:xtic(1)"), std::string::npos) << script;
  EXPECT_NE(script.find("using 4:5 title"), std::string::npos) << script;
  EXPECT_THROW(BuildBarChartScript("t", "y", {"a"}, {"s"}, {{1.0}}, "/tmp/x.svg", {{0.1, 0.2}}), ConfigError);
  if (GnuplotAvailable()) {
    const std::string output = (dir_ / "rms-errors.svg").string();
    RenderBarChart("t", "y", {"a", "b"}, {"EPS", "EHPV"}, {{1.0, 2.0}, {3.0, std::nan("")}}, output,
                   {{0.1, 0.2}, {0.3, 0.4}});
    EXPECT_NE(ReadFile(output).find("<svg"), std::string::npos);
  }
}

TEST_F(PlotTest, GnuplotFailureThrowsNamingCommandAndExitStatus) {
  EHSTEER_REQUIRE_GNUPLOT();
  PlotSpec spec = TwoPanelSpec("bad.svg");
  spec.panels[0].lines[0].style = "no_such_style";
  try {
    RenderPlot(spec);
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("gnuplot"), std::string::npos) << message;
    EXPECT_NE(message.find("exit status 1"), std::string::npos) << message;
  }
  EXPECT_FALSE(fs::exists(spec.output_path)) << "a failed render must not leave an image";
  EXPECT_TRUE(fs::exists(spec.output_path + ".gp")) << "the script stays for debugging";
}

// A thread draws its plots in one gnuplot session (plot.cc): a plot after a failed one, and
// after one with other settings, is byte for byte what a gnuplot of its own draws from its script.
TEST_F(PlotTest, PlotsInOneSessionMatchAGnuplotOfTheirOwnAfterAFailure) {
  EHSTEER_REQUIRE_GNUPLOT();
  XYPlotSpec xy;
  xy.csv_path = csv_;
  xy.title = "path";
  xy.lines = {XYLine{"tractor", "x_m", "y_m"}};
  xy.output_path = (dir_ / "first.svg").string();
  PlotXY(xy);  // equal axes, a setting the next plot must not inherit
  PlotSpec bad = TwoPanelSpec("bad.svg");
  bad.panels[0].lines[0].style = "no_such_style";
  EXPECT_THROW(RenderPlot(bad), std::runtime_error);
  const PlotSpec spec = TwoPanelSpec("after.svg");
  RenderPlot(spec);
  const fs::path alone = dir_ / "alone.svg";
  std::string script = ReadFile(spec.output_path + ".gp");
  const std::string from = "set output '" + fs::absolute(spec.output_path).string() + "'";
  const std::size_t at = script.find(from);
  ASSERT_NE(at, std::string::npos) << script;
  script.replace(at, from.size(), "set output '" + fs::absolute(alone).string() + "'");
  std::ofstream(dir_ / "alone.gp") << script;
  ASSERT_EQ(std::system(fmt::format("gnuplot '{}'", (dir_ / "alone.gp").string()).c_str()), 0);
  const std::string in_session = ReadFile(spec.output_path);
  EXPECT_NE(in_session.find("<svg"), std::string::npos);
  EXPECT_TRUE(in_session == ReadFile(alone)) << "the session's image differs from " << alone;
}

TEST_F(PlotTest, ScriptEscapesQuotesInTitles) {
  PlotSpec spec = TwoPanelSpec("escaped.svg");
  spec.panels[0].title = R"(say "hi")";
  const std::string script = BuildPlotScript(spec);
  EXPECT_NE(script.find(R"(set title 'say "hi"')"), std::string::npos) << script;
}

TEST_F(PlotTest, RejectsUnknownImageExtension) {
  EXPECT_THROW(BuildPlotScript(TwoPanelSpec("step.jpg")), ConfigError);
}

TEST_F(PlotTest, RejectsMissingCsv) {
  PlotSpec spec = TwoPanelSpec("step.svg");
  spec.csv_path = (dir_ / "missing.csv").string();
  EXPECT_THROW(BuildPlotScript(spec), ConfigError);
}

TEST_F(PlotTest, RejectsStyleThatCouldInjectCommands) {
  PlotSpec spec = TwoPanelSpec("step.svg");
  spec.panels[0].lines[0].style = "lines; system 'true'";
  EXPECT_THROW(BuildPlotScript(spec), ConfigError);
}

TEST_F(PlotTest, LooksColumnsUpByNameInTheCsvHeader) {
  PlotSpec spec = TwoPanelSpec("step.svg");
  const std::string script = BuildPlotScript(spec);
  EXPECT_NE(script.find("skip 1 using 1:2 axes x1y1"), std::string::npos) << script;  // target_deg
  EXPECT_NE(script.find("skip 1 using 1:4 axes x1y2"), std::string::npos) << script;  // p_a_bar
  // The same names find the same signals in a CSV whose columns come in another order.
  const std::string reordered = (dir_ / "reordered.csv").string();
  {
    std::ofstream out(reordered);
    out << "p_a_bar,angle_deg,time_s,target_deg\n1,2,0,3\n2,3,1,4\n";
  }
  spec.csv_path = reordered;
  const std::string again = BuildPlotScript(spec);
  EXPECT_NE(again.find("skip 1 using 3:4 axes x1y1"), std::string::npos) << again;
  EXPECT_NE(again.find("skip 1 using 3:1 axes x1y2"), std::string::npos) << again;
  XYPlotSpec xy;
  xy.csv_path = csv_;
  xy.lines = {XYLine{"tractor", "x_m", "y_m"}};
  xy.output_path = (dir_ / "xy.svg").string();
  EXPECT_NE(BuildXYScript(xy).find("skip 1 using 5:6 with"), std::string::npos);
}

TEST_F(PlotTest, RejectsUnknownColumnNamingItAndTheCsv) {
  PlotSpec spec = TwoPanelSpec("step.svg");
  spec.panels[1].lines[0].column = "p_c_bar";
  try {
    BuildPlotScript(spec);
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("panels[1].lines[0].column"), std::string::npos) << message;
    EXPECT_NE(message.find("p_c_bar"), std::string::npos) << message;
    EXPECT_NE(message.find("run.csv"), std::string::npos) << message;
  }
  spec = TwoPanelSpec("step.svg");
  spec.time_column = "t";
  EXPECT_THROW(BuildPlotScript(spec), ConfigError);
  XYPlotSpec xy;
  xy.csv_path = csv_;
  xy.lines = {XYLine{"tractor", "x_m", "north_m"}};
  xy.output_path = (dir_ / "xy.svg").string();
  EXPECT_THROW(BuildXYScript(xy), ConfigError);
}

TEST_F(PlotTest, BarChartRejectsValuesNotMatchingSeries) {
  EXPECT_THROW(BuildBarChartScript("t", "y", {"a", "b"}, {"s1", "s2"}, {{1.0, 2.0}, {3.0}},
                                   (dir_ / "bars.svg").string()),
               ConfigError);
}

TEST(GnuplotStringTest, IsSingleQuotedWithQuotesDoubledAndControlCharactersBlanked) {
  // Single-quoted gnuplot strings expand nothing: no backquotes, no backslash escapes.
  EXPECT_EQ(GnuplotString("it's a\"b\\c\nd\te\x1b[31m"), "'it''s a\"b\\c d e [31m'");
  EXPECT_EQ(GnuplotString("a`id`b"), "'a`id`b'");
}

// Hostile text in every field that reaches a script: none of it may run a command. Each payload
// would create `marker` if gnuplot (or a shell) evaluated it.
TEST_F(PlotTest, HostileTextInNamesTitlesLabelsAndPathsRunsNothing) {
  EHSTEER_REQUIRE_GNUPLOT();
  const fs::path marker = dir_ / "PWNED";
  const std::string touch = "touch " + marker.string();
  const std::vector<std::string> payloads = {
      "a`" + touch + "`b",
      "x\" system(\"" + touch + "\") \"",
      "x' . system('" + touch + "') . '",
      "x\nsystem \"" + touch + "\"\n",
      "x'\n!" + touch + "\n'",
      "@" + touch,
      "$(" + touch + ")",
  };
  for (std::size_t i = 0; i < payloads.size(); ++i) {
    const std::string& bad = payloads[i];
    SCOPED_TRACE(bad);
    // A folder whose name is itself hostile holds the CSV copy and the images.
    const fs::path folder = dir_ / fmt::format("run{}{}", i, "`touch PWNED`'$(touch PWNED)");
    fs::create_directories(folder);
    const fs::path csv = folder / "in`id`.csv";
    fs::copy_file(csv_, csv);

    PlotSpec spec = TwoPanelSpec("unused.svg");
    spec.csv_path = csv.string();
    spec.title = bad;
    spec.xlabel = bad;
    for (PlotPanel& panel : spec.panels) {
      panel.title = bad;
      panel.ylabel = bad;
      panel.y2label = bad;
      for (Line& line : panel.lines) line.column_label = bad;
    }
    spec.output_path = (folder / "plot.svg").string();
    EXPECT_NO_THROW(RenderPlot(spec));

    XYPlotSpec xy;
    xy.csv_path = csv.string();
    xy.title = bad;
    xy.xlabel = bad;
    xy.ylabel = bad;
    xy.lines = {XYLine{bad, "x_m", "y_m"}};
    xy.output_path = (folder / "xy.svg").string();
    EXPECT_NO_THROW(PlotXY(xy));

    const std::string bars = (folder / "bars.svg").string();
    EXPECT_NO_THROW(RenderBarChart(bad, bad, {bad, "EOD", bad + "\nEOD", "two words"}, {bad, bad},
                                   {{1.0, 2.0}, {3.0, 4.0}, {5.0, 6.0}, {7.0, 8.0}}, bars));
    EXPECT_NE(ReadFile(bars).find("two words"), std::string::npos) << "labels with spaces are drawn";
    EXPECT_FALSE(fs::exists(marker)) << "payload " << i << " ran a command";
    fs::remove(marker);
    EXPECT_FALSE(fs::exists(fs::current_path() / "PWNED")) << "payload " << i << " ran a command";
    EXPECT_NE(ReadFile(spec.output_path).find("<svg"), std::string::npos);
  }
}

}  // namespace
}  // namespace ehsteer::experiments
