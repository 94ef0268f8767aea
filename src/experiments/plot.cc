#include "experiments/plot.h"

#include <fmt/format.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "common/error.h"

namespace ehsteer::experiments {
namespace {

namespace fs = std::filesystem;

// Left/right margins in character widths, fixed so stacked panels line their axes up.
constexpr int kLeftMarginChars = 12;
constexpr int kRightMarginChars = 4;
constexpr int kRightMarginWithY2Chars = 12;
constexpr int kBarChartWidthPx = 900;
constexpr int kBarChartHeightPx = 450;
// Bar-chart labels longer than this are drawn slanted so neighbours do not overlap.
constexpr std::size_t kMaxUprightLabelChars = 10;
constexpr double kBarChartHeadroom = 1.1;

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

// `set terminal ...` for the output's extension.
std::string TerminalLine(const std::string& output_path, int width_px, int height_px) {
  const std::string ext = Lower(fs::path(output_path).extension().string());
  if (ext == ".svg") {
    return fmt::format(
        "set terminal svg size {},{} dynamic noenhanced font 'Sans,11' background rgb 'white'",
        width_px, height_px);
  }
  if (ext == ".png") {
    return fmt::format(
        "set terminal pngcairo size {},{} noenhanced font 'Sans,10' background rgb 'white'",
        width_px, height_px);
  }
  ThrowConfigError("output_path", output_path, "extension must be .svg or .png");
}

void RequireOutputPath(const std::string& output_path) {
  if (output_path.empty()) ThrowConfigError("output_path", "\"\"", "must name the image file");
}

void RequireSize(std::string_view field, int px) {
  if (px <= 0) ThrowConfigError(field, fmt::format("{}", px), "must be > 0");
}

// The column names of a CSV's header row (its first line), split at commas.
std::vector<std::string> CsvHeader(const std::string& csv_path) {
  std::ifstream in(csv_path);
  std::string line;
  if (!in || !std::getline(in, line)) return {};
  if (!line.empty() && line.back() == '\r') line.pop_back();
  std::vector<std::string> names;
  std::size_t from = 0;
  while (true) {
    const std::size_t comma = line.find(',', from);
    names.push_back(line.substr(from, comma == std::string::npos ? std::string::npos : comma - from));
    if (comma == std::string::npos) break;
    from = comma + 1;
  }
  return names;
}

// The 1-based position of the column `name` in `header` (of csv_path); ConfigError naming the
// spec field, the name and the file when the header has no such column.
int ColumnNumber(std::string_view field, const std::string& name, const std::vector<std::string>& header,
                 const std::string& csv_path) {
  const auto it = std::find(header.begin(), header.end(), name);
  if (name.empty() || it == header.end()) {
    std::string known;
    for (const auto& h : header) known += (known.empty() ? "" : ", ") + h;
    ThrowConfigError(field, GnuplotString(name),
                     fmt::format("is not a column of {} (its header: {})", csv_path, known));
  }
  return static_cast<int>(it - header.begin()) + 1;
}

void RequireStyle(std::string_view field, const std::string& style) {
  if (style.empty() || style.find_first_of(";\n\r`\"@$") != std::string::npos) {
    ThrowConfigError(field, GnuplotString(style),
                     "must be a non-empty gnuplot `with` clause without ';', line breaks, "
                     "backquotes, double quotes, '@' or '$'");
  }
}

void RequireCsv(std::string_view field, const std::string& csv_path) {
  if (!fs::is_regular_file(csv_path)) ThrowConfigError(field, csv_path, "no such file");
}

std::string AbsolutePath(const std::string& path) { return fs::absolute(path).string(); }

// Single-quoted for /bin/sh.
std::string ShellQuote(const std::string& text) {
  std::string quoted = "'";
  for (const char c : text) {
    if (c == '\'') {
      quoted += "'\\''";
    } else {
      quoted += c;
    }
  }
  return quoted + "'";
}

std::string SetOutputLine(const std::string& output_path) {
  return "set output " + GnuplotString(AbsolutePath(output_path));
}

void WriteScript(const std::string& script_path, const std::string& script) {
  std::ofstream out(script_path);
  out << script;
  out.close();
  if (!out) throw std::runtime_error(fmt::format("cannot write gnuplot script '{}'", script_path));
}

// Runs `gnuplot <script_path>` directly (no shell: nothing in the path is interpreted), with
// its stdout and stderr collected; returns the exit status (-1 when it did not exit normally).
int RunGnuplot(const std::string& script_path, std::string& messages) {
  // Close-on-exec: a gnuplot started by another thread (reproduce runs scenarios in parallel)
  // must not inherit this pipe, or this read would wait for that gnuplot too. The child's
  // stdout / stderr, made by dup2, stay open across its exec.
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) throw std::runtime_error("cannot create a pipe for gnuplot");
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fds[1], STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&actions, fds[1], STDERR_FILENO);
  posix_spawn_file_actions_addclose(&actions, fds[0]);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  std::string program(kGnuplotCommand);
  std::string script = script_path;
  char* argv[] = {program.data(), script.data(), nullptr};
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, program.c_str(), &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(fds[1]);
  if (rc != 0) {
    ::close(fds[0]);
    messages = std::strerror(rc);
    return -1;
  }
  std::array<char, 512> buffer{};
  for (;;) {
    const ssize_t n = ::read(fds[0], buffer.data(), buffer.size());
    if (n > 0) {
      messages.append(buffer.data(), static_cast<std::size_t>(n));
    } else if (n == 0 || errno != EINTR) {
      break;
    }
  }
  ::close(fds[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return -1;
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// One gnuplot per thread, kept for all the thread's plots: starting gnuplot costs about 30 ms
// of CPU, most of a small plot's cost (`reproduce` draws 38). For each script it sends
//   reset session; reset errors; load '<script>'; unset output; print <marker> GPVAL_ERRNO
// (`unset output` closes the image; gnuplot prints to stderr) and reads gnuplot's output up to
// the marker line. A script that fails in a session is run again alone (RunGnuplot), which gives
// the error its exit status and message as before; a session whose gnuplot died is restarted.
// The images are byte for byte those of a gnuplot of their own (`reset session` restores every
// default). gnuplot's stdin is a socket, written with MSG_NOSIGNAL, so a dead gnuplot is an
// error here rather than a SIGPIPE; every descriptor is close-on-exec, as in RunGnuplot.
class GnuplotSession {
 public:
  GnuplotSession() = default;
  GnuplotSession(const GnuplotSession&) = delete;
  GnuplotSession& operator=(const GnuplotSession&) = delete;
  ~GnuplotSession() { Close(); }

  /// True if gnuplot ran the script and reported no error (warnings go to `messages`).
  bool Render(const std::string& script_path, std::string& messages) {
    if (pid_ < 0 && !Start()) return false;
    const std::string commands = "reset session\nreset errors\nload " + GnuplotString(AbsolutePath(script_path)) +
                                 "\nunset output\nprint sprintf('" + std::string(kMarker) + " %d', GPVAL_ERRNO)\n";
    if (!SendAll(commands)) {
      Close();
      return false;
    }
    // The marker is gnuplot's last line for this script: at the start of a line (a message that
    // quotes a title holding the marker text cannot end the read early).
    std::string text;
    std::size_t at = std::string::npos;
    std::array<char, 512> buffer{};
    for (;;) {
      at = text.rfind(kMarker);
      if (at != std::string::npos && (at == 0 || text[at - 1] == '\n') && text.find('\n', at) != std::string::npos) {
        break;
      }
      const ssize_t n = ::read(out_, buffer.data(), buffer.size());
      if (n > 0) {
        text.append(buffer.data(), static_cast<std::size_t>(n));
      } else if (n == 0 || errno != EINTR) {
        Close();  // gnuplot died: its output so far is no verdict
        return false;
      }
    }
    const std::size_t end = text.find('\n', at);
    const std::string status = text.substr(at + kMarker.size(), end - at - kMarker.size());
    messages = text.substr(0, at);
    // Anything unexpected (output after the marker, an error) ends the session: the next plot
    // starts a fresh gnuplot, so no stale line can be read as its verdict.
    const bool ok = end + 1 == text.size() && status == " 0";
    if (!ok) Close();
    return ok;
  }

 private:
  static constexpr std::string_view kMarker = "@@ehsteer-plot-done";

  bool Start() {
    int in[2];
    int out[2];
    if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, in) != 0) return false;
    if (::pipe2(out, O_CLOEXEC) != 0) {
      ::close(in[0]);
      ::close(in[1]);
      return false;
    }
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, in[1], STDIN_FILENO);
    posix_spawn_file_actions_adddup2(&actions, out[1], STDOUT_FILENO);
    posix_spawn_file_actions_adddup2(&actions, out[1], STDERR_FILENO);
    std::string program(kGnuplotCommand);
    char* argv[] = {program.data(), nullptr};
    pid_t pid = 0;
    const int rc = posix_spawnp(&pid, program.c_str(), &actions, nullptr, argv, environ);
    posix_spawn_file_actions_destroy(&actions);
    ::close(in[1]);
    ::close(out[1]);
    if (rc != 0) {
      ::close(in[0]);
      ::close(out[0]);
      return false;
    }
    pid_ = pid;
    in_ = in[0];
    out_ = out[0];
    return true;
  }

  bool SendAll(const std::string& text) const {
    std::size_t sent = 0;
    while (sent < text.size()) {
      const ssize_t n = ::send(in_, text.data() + sent, text.size() - sent, MSG_NOSIGNAL);
      if (n > 0) {
        sent += static_cast<std::size_t>(n);
      } else if (n < 0 && errno != EINTR) {
        return false;
      }
    }
    return true;
  }

  void Close() {
    if (pid_ < 0) return;
    ::close(in_);  // end of input: gnuplot exits
    ::close(out_);
    int status = 0;
    while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
    pid_ = in_ = out_ = -1;
  }

  pid_t pid_ = -1;
  int in_ = -1;
  int out_ = -1;
};

// Writes <output>.gp, runs gnuplot on it, and checks the image appeared.
void RenderScript(const std::string& output_path, const std::string& script) {
  const fs::path parent = fs::absolute(output_path).parent_path();
  std::error_code ignored;
  fs::create_directories(parent, ignored);
  const std::string script_path = output_path + ".gp";
  WriteScript(script_path, script);

  const std::string command = fmt::format("{} {}", kGnuplotCommand, ShellQuote(script_path));
  std::string messages;
  thread_local GnuplotSession session;
  int exit_status = 0;
  if (!session.Render(script_path, messages)) {
    messages.clear();
    exit_status = RunGnuplot(script_path, messages);
  }
  if (exit_status != 0) {
    // A half-written image would pass for a result; the script stays for debugging.
    fs::remove(output_path, ignored);
    throw std::runtime_error(fmt::format("plot command `{}` failed with exit status {}{}{}",
                                         command, exit_status, messages.empty() ? "" : ": ",
                                         messages));
  }
  if (!fs::is_regular_file(output_path) || fs::file_size(output_path) == 0) {
    throw std::runtime_error(
        fmt::format("plot command `{}` exited with status 0 but wrote no image '{}'{}{}", command,
                    output_path, messages.empty() ? "" : ": ", messages));
  }
}

// A label in a data block: data lines take only double-quoted strings (a single quote is an
// ordinary character there), and gnuplot evaluates nothing in data (no backquotes, no escapes),
// so a double quote becomes ' and a control character a space: one line, one field.
std::string DataLabel(std::string_view text) {
  std::string label = "\"";
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"') {
      label += '\'';
    } else if (u < 0x20 || u == 0x7F) {
      label += ' ';
    } else {
      label += c;
    }
  }
  return label + "\"";
}

std::string Header(const std::string& output_path) {
  return fmt::format("# Written by ehsteer experiments/plot. Re-render: gnuplot {}\n",
                     ShellQuote(output_path + ".gp"));
}

}  // namespace

std::string GnuplotString(std::string_view text) {
  // Single quotes: gnuplot expands neither backquotes (command substitution) nor backslash
  // escapes inside them; the only special character is the quote itself, written twice.
  std::string quoted = "'";
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '\'') {
      quoted += "''";
    } else if (u < 0x20 || u == 0x7F) {
      if (c != '\r') quoted += ' ';  // a line break would end the command
    } else {
      quoted += c;
    }
  }
  return quoted + "'";
}

bool GnuplotAvailable() {
  const char* path = std::getenv("PATH");
  std::string_view dirs = path != nullptr ? path : "/usr/bin:/bin";
  while (true) {
    const std::size_t colon = dirs.find(':');
    const fs::path dir(dirs.substr(0, colon));
    const fs::path candidate = (dir.empty() ? fs::path(".") : dir) / kGnuplotCommand;
    if (::access(candidate.c_str(), X_OK) == 0 && fs::is_regular_file(candidate)) return true;
    if (colon == std::string_view::npos) return false;
    dirs.remove_prefix(colon + 1);
  }
}

std::string BuildPlotScript(const PlotSpec& spec) {
  RequireOutputPath(spec.output_path);
  RequireCsv("csv_path", spec.csv_path);
  const std::vector<std::string> header = CsvHeader(spec.csv_path);
  const int time_column = ColumnNumber("time_column", spec.time_column, header, spec.csv_path);
  RequireSize("width_px", spec.width_px);
  RequireSize("height_px_per_panel", spec.height_px_per_panel);
  if (spec.panels.empty()) ThrowConfigError("panels.size()", "0", "needs at least one panel");
  bool any_y2 = false;
  std::vector<std::vector<int>> columns(spec.panels.size());  // of each panel's lines, 1-based
  for (std::size_t p = 0; p < spec.panels.size(); ++p) {
    const PlotPanel& panel = spec.panels[p];
    if (panel.lines.empty()) {
      ThrowConfigError(fmt::format("panels[{}].lines.size()", p), "0", "needs at least one line");
    }
    for (std::size_t l = 0; l < panel.lines.size(); ++l) {
      const Line& line = panel.lines[l];
      const std::string field = fmt::format("panels[{}].lines[{}]", p, l);
      columns[p].push_back(ColumnNumber(field + ".column", line.column, header, spec.csv_path));
      RequireStyle(field + ".style", line.style);
      if (line.axes != "x1y1" && line.axes != "x1y2") {
        ThrowConfigError(field + ".axes", GnuplotString(line.axes), "must be \"x1y1\" or \"x1y2\"");
      }
      any_y2 = any_y2 || line.axes == "x1y2";
    }
  }

  const int panel_count = static_cast<int>(spec.panels.size());
  const std::string csv = GnuplotString(AbsolutePath(spec.csv_path));
  std::string s = Header(spec.output_path);
  s += TerminalLine(spec.output_path, spec.width_px, spec.height_px_per_panel * panel_count) + "\n";
  s += SetOutputLine(spec.output_path) + "\n";
  s += "set datafile separator ','\n";
  s += "set grid\n";
  s += "set key outside top center horizontal samplen 2\n";       // never over the data
  s += "set offsets graph 0, graph 0, graph 0.05, graph 0.05\n";  // lines clear of the frame
  s += fmt::format("set lmargin {}\nset rmargin {}\n", kLeftMarginChars,
                   any_y2 ? kRightMarginWithY2Chars : kRightMarginChars);
  s += fmt::format("set multiplot layout {},1", panel_count);
  if (!spec.title.empty()) s += " title " + GnuplotString(spec.title);
  s += "\n";
  for (int p = 0; p < panel_count; ++p) {
    const PlotPanel& panel = spec.panels[static_cast<std::size_t>(p)];
    const bool panel_y2 = std::any_of(panel.lines.begin(), panel.lines.end(),
                                      [](const Line& l) { return l.axes == "x1y2"; });
    s += fmt::format("# panel {}\n", p + 1);
    s += "set title " + GnuplotString(panel.title) + "\n";
    s += "set ylabel " + GnuplotString(panel.ylabel) + "\n";
    s += "set xlabel " + GnuplotString(p + 1 == panel_count ? spec.xlabel : "") + "\n";
    if (panel_y2) {
      s += "set ytics nomirror\nset y2tics\nset y2label " + GnuplotString(panel.y2label) + "\n";
    } else {
      s += "set ytics mirror\nunset y2tics\nset y2label ''\n";
    }
    s += "plot ";
    for (std::size_t l = 0; l < panel.lines.size(); ++l) {
      const Line& line = panel.lines[l];
      if (l > 0) s += ", \\\n     ";
      s += fmt::format("{} skip 1 using {}:{} axes {} with {} title {}", csv, time_column,
                       columns[static_cast<std::size_t>(p)][l], line.axes, line.style,
                       GnuplotString(line.column_label));
    }
    s += "\n";
  }
  s += "unset multiplot\nset output\n";
  return s;
}

std::string BuildXYScript(const XYPlotSpec& spec) {
  RequireOutputPath(spec.output_path);
  RequireSize("width_px", spec.width_px);
  RequireSize("height_px", spec.height_px);
  if (spec.lines.empty()) ThrowConfigError("lines.size()", "0", "needs at least one line");
  std::vector<std::pair<int, int>> columns;  // (x, y) of each line, 1-based
  for (std::size_t l = 0; l < spec.lines.size(); ++l) {
    const XYLine& line = spec.lines[l];
    const std::string field = fmt::format("lines[{}]", l);
    RequireStyle(field + ".style", line.style);
    if (line.csv_path.empty()) {
      RequireCsv("csv_path", spec.csv_path);
    } else {
      RequireCsv(field + ".csv_path", line.csv_path);
    }
    const std::string& csv = line.csv_path.empty() ? spec.csv_path : line.csv_path;
    const std::vector<std::string> header = CsvHeader(csv);
    columns.emplace_back(ColumnNumber(field + ".x_column", line.x_column, header, csv),
                         ColumnNumber(field + ".y_column", line.y_column, header, csv));
  }

  std::string s = Header(spec.output_path);
  s += TerminalLine(spec.output_path, spec.width_px, spec.height_px) + "\n";
  s += SetOutputLine(spec.output_path) + "\n";
  s += "set datafile separator ','\n";
  s += "set grid\n";
  s += "set key outside top center horizontal samplen 2\n";
  s += "set size ratio -1\n";  // one metre is as long on x as on y
  s += "set title " + GnuplotString(spec.title) + "\n";
  s += "set xlabel " + GnuplotString(spec.xlabel) + "\n";
  s += "set ylabel " + GnuplotString(spec.ylabel) + "\n";
  s += "plot ";
  for (std::size_t l = 0; l < spec.lines.size(); ++l) {
    const XYLine& line = spec.lines[l];
    if (l > 0) s += ", \\\n     ";
    const std::string& csv = line.csv_path.empty() ? spec.csv_path : line.csv_path;
    s += fmt::format("{} skip 1 using {}:{} with {} title {}", GnuplotString(AbsolutePath(csv)),
                     columns[l].first, columns[l].second, line.style, GnuplotString(line.label));
  }
  s += "\nset output\n";
  return s;
}

std::string BuildBarChartScript(const std::string& title, const std::string& ylabel,
                                const std::vector<std::string>& labels,
                                const std::vector<std::string>& series_names,
                                const std::vector<std::vector<double>>& values,
                                const std::string& output_path,
                                const std::vector<std::vector<double>>& errors) {
  RequireOutputPath(output_path);
  const bool with_errors = !errors.empty();
  if (with_errors && errors.size() != values.size()) {
    ThrowConfigError("errors.size()", fmt::format("{}", errors.size()),
                     fmt::format("must equal values.size() = {} (or be empty)", values.size()));
  }
  if (labels.empty()) ThrowConfigError("labels.size()", "0", "needs at least one label");
  if (series_names.empty()) {
    ThrowConfigError("series_names.size()", "0", "needs at least one series");
  }
  if (values.size() != labels.size()) {
    ThrowConfigError("values.size()", fmt::format("{}", values.size()),
                     fmt::format("must equal labels.size() = {}", labels.size()));
  }
  double lo = 0.0;
  double hi = 0.0;
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (values[i].size() != series_names.size()) {
      ThrowConfigError(fmt::format("values[{}].size()", i), fmt::format("{}", values[i].size()),
                       fmt::format("must equal series_names.size() = {}", series_names.size()));
    }
    if (with_errors && errors[i].size() != values[i].size()) {
      ThrowConfigError(fmt::format("errors[{}].size()", i), fmt::format("{}", errors[i].size()),
                       fmt::format("must equal values[{}].size() = {}", i, values[i].size()));
    }
    for (std::size_t j = 0; j < values[i].size(); ++j) {
      const double v = values[i][j];
      if (!std::isfinite(v)) continue;
      const double e = with_errors && std::isfinite(errors[i][j]) ? std::fabs(errors[i][j]) : 0.0;
      lo = std::min(lo, v - e);
      hi = std::max(hi, v + e);
    }
  }

  std::string s = Header(output_path);
  s += TerminalLine(output_path, kBarChartWidthPx, kBarChartHeightPx) + "\n";
  s += SetOutputLine(output_path) + "\n";
  s += "set title " + GnuplotString(title) + "\n";
  s += "set ylabel " + GnuplotString(ylabel) + "\n";
  s += "set style data histograms\n";
  // With errors: each bar carries a +-error whisker (e.g. the spread over repetitions).
  s += with_errors ? "set style histogram errorbars gap 1 lw 1\n" : "set style histogram clustered gap 1\n";
  s += "set style fill solid 0.8 border -1\n";
  s += "set grid ytics\n";
  s += "set key outside top center horizontal\n";
  s += "set xzeroaxis\n";
  s += "set datafile missing '?'\n";
  if (hi > lo) {
    // Bars grow from zero, so zero is always in range.
    s +=
        fmt::format("set yrange [{:.6g}:{:.6g}]\n", kBarChartHeadroom * lo, kBarChartHeadroom * hi);
  }
  const bool long_labels = std::any_of(labels.begin(), labels.end(), [](const std::string& l) {
    return l.size() > kMaxUprightLabelChars;
  });
  if (long_labels) s += "set xtics rotate by -30\n";

  // Data block: a quoted label, then one column per series; '?' marks a missing value.
  s += "$bars << EOD\n";
  for (std::size_t i = 0; i < labels.size(); ++i) {
    s += DataLabel(labels[i]);
    for (std::size_t j = 0; j < values[i].size(); ++j) {
      const double v = values[i][j];
      s += std::isfinite(v) ? fmt::format(" {}", v) : std::string(" ?");
      if (with_errors) {
        const double e = errors[i][j];
        s += std::isfinite(e) && std::isfinite(v) ? fmt::format(" {}", std::fabs(e)) : std::string(" 0");
      }
    }
    s += "\n";
  }
  s += "EOD\n";
  s += "plot ";
  for (std::size_t j = 0; j < series_names.size(); ++j) {
    if (j > 0) s += ", \\\n     ";
    if (with_errors) {
      s += fmt::format("$bars using {}:{}{} title {}", 2 + 2 * j, 3 + 2 * j, j == 0 ? ":xtic(1)" : "",
                       GnuplotString(series_names[j]));
    } else {
      s += fmt::format("$bars using {}{} title {}", j + 2, j == 0 ? ":xtic(1)" : "",
                       GnuplotString(series_names[j]));
    }
  }
  s += "\nset output\n";
  return s;
}

void RenderPlot(const PlotSpec& spec) { RenderScript(spec.output_path, BuildPlotScript(spec)); }

void PlotXY(const XYPlotSpec& spec) { RenderScript(spec.output_path, BuildXYScript(spec)); }

void RenderBarChart(const std::string& title, const std::string& ylabel,
                    const std::vector<std::string>& labels,
                    const std::vector<std::string>& series_names,
                    const std::vector<std::vector<double>>& values,
                    const std::string& output_path,
                    const std::vector<std::vector<double>>& errors) {
  RenderScript(output_path,
               BuildBarChartScript(title, ylabel, labels, series_names, values, output_path, errors));
}

}  // namespace ehsteer::experiments
