#include "experiments/ledger.h"

#include <algorithm>
#include <map>
#include <utility>

#include <fmt/format.h>

#include "experiments/key_sources.h"
#include "experiments/report.h"
#include "sim/hil_simulation.h"
#include "vehicle/tractor.h"

namespace ehsteer::experiments {

namespace {

const std::vector<std::string> kKinds = {"thesis", "datasheet", "fitted", "choice", "test"};

std::string Counts(const std::vector<LedgerRow>& rows) {
  std::map<std::string, int> n;
  std::vector<std::string> missing;
  for (const auto& r : rows) {
    ++n[r.kind];
    if (r.kind.empty()) missing.push_back(r.key);
  }
  std::string out = fmt::format("{} parameters:", rows.size());
  for (const auto& k : kKinds) out += fmt::format(" {} {},", n[k], k);
  out.back() = '.';
  int unruled = 0;
  for (const auto& r : rows) unruled += r.kind == "choice" && r.source.starts_with("rule: none recorded") ? 1 : 0;
  if (unruled > 0) out += fmt::format(" {} of the choices have no rule recorded (\"rule: none recorded\").", unruled);
  if (!missing.empty()) {
    out += fmt::format(" NO SOURCE STATED for {} (add them to src/experiments/key_sources.cc):", missing.size());
    for (const auto& m : missing) out += " " + m;
  }
  return out;
}

// Parameters that are not scenario keys (set in code only): value read from the code's own
// defaults, source stated here (the one place for them). docs/scenarios.md lists them too.
std::vector<LedgerRow> CodeOnlyRows() {
  const sim::SimConfig c;
  const auto& area = c.plant.ehpv.metering_area_mm2;
  std::string table;
  for (std::size_t i = 0; i < area.size(); ++i) table += fmt::format("{}{}:{}", i ? " " : "", area.x(i), area.y(i));
  const auto kmh = [](double v) { return fmt::format("{:.0f}", vehicle::SteeringLoadFromSpeed(v / 3.6)); };
  return {
      {"(code) ehpv metering_area_mm2", "fitted", table,
       "derived once from the docs/system.md 4.2 fit at 19.3 L/min and 40 C (spool fraction:mm2; docs/plant.md, Calibration)",
       ""},
      {"(code) field load vs speed", "thesis",
       fmt::format("0 km/h {} N, 1 km/h {} N, 3 km/h {} N", kmh(0.0), kmh(1.0), kmh(3.0)),
       "docs/system.md 4.4: 9380 N standing, 1548 N at 1 km/h, 1165 N at 3 km/h (cylinder force)", ""},
      {"(code) cylinder end_stop_stiffness_n_m", "choice", fmt::format("{}", c.plant.cylinder.end_stop_stiffness_n_m),
       "rule (numerics): stiff enough that relief pressure (26.5 kN) pushes the piston only 1.3 mm past it", ""},
      {"(code) cylinder end_stop_damping_n_s_m", "choice", fmt::format("{}", c.plant.cylinder.end_stop_damping_n_s_m),
       "rule (numerics): damps the stop's bounce", ""},
      {"(code) controller direction_deadband_deg_s", "choice",
       fmt::format("{}", c.ecu.controller.direction_deadband_deg_s),
       "rule: no direction of motion while the target is still (docs/controllers.md)", ""},
      {"(code) tractor max_steer_rad", "choice", fmt::format("{}", c.field.tractor.max_steer_rad),
       "rule: a typical front-wheel lock of a tractor this size (docs/vehicle.md)", ""},
  };
}

}  // namespace

std::vector<LedgerRow> BuildLedger(const std::vector<Scenario>& scenarios) {
  Scenario defaults = ParseScenario("", "the twin's defaults");
  std::vector<std::vector<KeyInfo>> per_scenario;
  for (Scenario s : scenarios) per_scenario.push_back(ListKeys(s));
  std::vector<LedgerRow> rows;
  const auto keys = ListKeys(defaults);
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const KeyInfo& k = keys[i];
    if (k.source_kind == ToString(SourceKind::kLabel)) continue;
    LedgerRow row{k.key, k.source_kind, k.value, k.source, ""};
    // value -> scenarios that set it (in the order met)
    std::vector<std::pair<std::string, std::vector<std::string>>> other;
    for (std::size_t j = 0; j < scenarios.size(); ++j) {
      const auto& info = per_scenario[j];
      if (i >= info.size() || info[i].key != k.key || info[i].value == k.value) continue;
      auto it = std::find_if(other.begin(), other.end(), [&](const auto& p) { return p.first == info[i].value; });
      if (it == other.end()) it = other.insert(other.end(), {info[i].value, {}});
      it->second.push_back(scenarios[j].sim.name);
    }
    for (const auto& [value, names] : other) {
      if (!row.scenarios.empty()) row.scenarios += "; ";
      row.scenarios += value + ":";
      for (std::size_t n = 0; n < names.size(); ++n) row.scenarios += (n ? ", " : " ") + names[n];
    }
    rows.push_back(std::move(row));
  }
  for (auto& r : CodeOnlyRows()) rows.push_back(std::move(r));
  return rows;
}

std::string LedgerText(const std::vector<LedgerRow>& rows) {
  std::string out = "Calibration ledger: every parameter of the twin, its value and where it comes from\n";
  out += "(thesis: docs/system.md section; datasheet: docs/datasheets.md document and page; fitted: set so the twin shows a\n"
         "thesis figure - tests of that figure are regression guards, not predictions; choice: the project's rule;\n"
         "test: the test's set-up). " + Counts(rows) + "\n";
  out += fmt::format("{:<38} {:<9} {:<14} {}\n", "key", "kind", "value", "source");
  for (const auto& r : rows) {
    out += fmt::format("{:<38} {:<9} {:<14} {}\n", r.key, r.kind.empty() ? "?" : r.kind, r.value,
                       r.source.empty() ? "(no source stated)" : r.source);
    if (!r.scenarios.empty()) out += fmt::format("{:<38} {:<9} {:<14} scenarios set {}\n", "", "", "", r.scenarios);
  }
  return out;
}

std::string LedgerHtml(const std::vector<LedgerRow>& rows) {
  std::string h = "<section id=\"ledger\">\n<h2>Calibration ledger</h2>\n";
  h += "<p>Every parameter of the twin, its value and where it comes from: <b>thesis</b> (a statement, with its "
       "section of docs/system.md), <b>datasheet</b> (docs/datasheets.md: document and page), <b>fitted</b> (set so that "
       "the twin shows a thesis figure: a test of that figure guards the fit and predicts nothing), "
       "<b>choice</b> (the project's rule), <b>test</b> (the test's set-up). " +
       HtmlEscape(Counts(rows)) + "</p>\n";
  h += "<table class=\"ledger\">\n<thead><tr><th>key</th><th>kind</th><th>value</th><th>source</th>"
       "<th>scenarios that set another value</th></tr></thead>\n<tbody>\n";
  for (const auto& r : rows) {
    h += fmt::format("<tr><td><code>{}</code></td><td>{}</td><td class=\"num\">{}</td><td>{}</td><td>{}</td></tr>\n",
                     HtmlEscape(r.key), HtmlEscape(r.kind.empty() ? "?" : r.kind), HtmlEscape(r.value),
                     HtmlEscape(r.source.empty() ? "(no source stated)" : r.source), HtmlEscape(r.scenarios));
  }
  h += "</tbody>\n</table>\n</section>\n";
  return h;
}

}  // namespace ehsteer::experiments
