// Plots of experiment outputs, rendered by gnuplot (this module only writes gnuplot scripts).
//
// Inputs: a CSV file with one header row of comma-separated column names and numeric columns,
// and a spec naming the columns to draw BY NAME: each name is looked up in the CSV's header when
// the script is built (the script then addresses the column by its position, as gnuplot's
// `using` does), so a change of the CSV's column order cannot draw the wrong signal; a name the
// header does not hold is a ConfigError naming the spec field, the name and the CSV. Outputs: the image at output_path,
// format chosen by its extension (.svg -> gnuplot `svg` terminal, .png -> `pngcairo`), and the
// script that drew it at `<output_path>.gp`, so a plot can be re-rendered or tweaked by hand with
// `gnuplot <output_path>.gp`. Paths inside the script are absolute.
//
//   RenderPlot:     time series, one panel per PlotPanel, stacked vertically (gnuplot multiplot),
//                   sharing the time axis; a Line on axes "x1y2" uses the panel's right axis.
//   PlotXY:         trajectories, x column against y column, equal scales on both axes.
//   RenderBarChart: clustered bars, one cluster per label, one bar per series (RMS comparisons);
//                   the data is embedded in the script, no CSV needed.
//
// Text (titles, labels, legends) is drawn literally: gnuplot's enhanced-text markup is off, so
// "p_A" keeps its underscore. Nothing user-given can run a command: every text and path goes
// into the script as a single-quoted gnuplot string (GnuplotString), in which gnuplot expands
// neither backquotes nor escapes, with ' doubled and control characters (line breaks, terminal
// escapes) blanked; paths are made absolute, so a name starting with '<' or '|' (gnuplot's pipes)
// cannot occur; gnuplot is started without a shell. Line::style is passed to gnuplot's `with`
// clause verbatim (e.g. "lines lw 2", "points pt 7"), so it must not hold ';', a line break, a
// backquote, a double quote, '@' or '$' (ConfigError).
//
// Errors: a bad spec throws ConfigError naming the field and value. If gnuplot is missing or
// fails, RenderPlot/PlotXY/RenderBarChart throw std::runtime_error naming the command, its exit
// status and gnuplot's own message.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace ehsteer::experiments {

/// The program run to render; it must be on PATH.
inline constexpr std::string_view kGnuplotCommand = "gnuplot";

struct Line {
  std::string column_label{};   // legend entry
  std::string column{};         // name of the CSV column of the values (its header)
  std::string axes = "x1y1";    // "x1y1" (left y axis) or "x1y2" (right y axis)
  std::string style = "lines";  // gnuplot `with` clause
};

struct PlotPanel {
  std::string title{};
  std::string ylabel{};
  std::vector<Line> lines{};
  std::string y2label{};  // right-axis label, used when a line is on "x1y2"
};

struct PlotSpec {
  std::string csv_path{};
  std::string time_column = "time_s";  // name of the CSV column of the shared x axis
  std::string xlabel = "time (s)";
  std::vector<PlotPanel> panels{};
  std::string output_path{};  // .svg or .png
  int width_px = 900;
  int height_px_per_panel = 300;
  std::string title{};  // above all panels; none when empty
};

struct XYLine {
  std::string label{};  // legend entry
  std::string x_column{};  // names of the CSV columns (the header of this line's CSV)
  std::string y_column{};
  std::string style = "lines";
  std::string csv_path{};  // empty: XYPlotSpec::csv_path (a reference path may live elsewhere)
};

struct XYPlotSpec {
  std::string csv_path{};
  std::string title{};
  std::string xlabel = "x (m)";
  std::string ylabel = "y (m)";
  std::vector<XYLine> lines{};
  std::string output_path{};  // .svg or .png
  int width_px = 700;
  int height_px = 700;
};

/// Renders a stacked time-series plot; writes `<output_path>.gp` and the image.
void RenderPlot(const PlotSpec& spec);

/// Renders an XY (trajectory) plot with equal axis scales.
void PlotXY(const XYPlotSpec& spec);

/// Renders clustered bars: values[i][j] is series j's value for labels[i]. A non-finite value
/// draws no bar (a metric that does not exist for that run). errors, when given (same shape),
/// draws a +-errors[i][j] whisker on each bar (non-finite: none).
void RenderBarChart(const std::string& title, const std::string& ylabel,
                    const std::vector<std::string>& labels,
                    const std::vector<std::string>& series_names,
                    const std::vector<std::vector<double>>& values, const std::string& output_path,
                    const std::vector<std::vector<double>>& errors = {});

/// The gnuplot scripts the functions above write (validated spec in, script text out).
std::string BuildPlotScript(const PlotSpec& spec);
std::string BuildXYScript(const XYPlotSpec& spec);
std::string BuildBarChartScript(const std::string& title, const std::string& ylabel,
                                const std::vector<std::string>& labels,
                                const std::vector<std::string>& series_names,
                                const std::vector<std::vector<double>>& values,
                                const std::string& output_path,
                                const std::vector<std::vector<double>>& errors = {});

/// A gnuplot single-quoted string literal holding `text` literally (control characters blanked).
std::string GnuplotString(std::string_view text);

/// True if kGnuplotCommand can be found on PATH.
bool GnuplotAvailable();

}  // namespace ehsteer::experiments
