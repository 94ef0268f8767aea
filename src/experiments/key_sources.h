// Where every scenario key's value comes from: the calibration ledger's one source of text.
//
// One entry per key of the scenario registry (scenario.cc, `ehsteer keys`), kept here in one table
// so that the registry's hunks stay small; the values themselves are never copied here, the ledger
// reads them from the registry. A test fails for a registry key without an entry and for an entry
// naming no key, so a key added or renamed elsewhere shows up at once.
//
// Kinds (docs/plant.md, "What was fitted and what is predicted"):
//   thesis     - a statement of the thesis, with its section of docs/system.md;
//   datasheet  - a figure of a datasheet, with its document and page as docs/datasheets.md gives them;
//   fitted     - a project value set so that the twin shows a thesis figure: an input of the
//                calibration, so a test of that figure guards the fit and predicts nothing;
//   choice     - a project choice, with its rule;
//   test       - the set-up of a test (docs/system.md 10) or of the run (duration, logging, metrics);
//   label      - text, not a parameter (left out of the ledger).
#pragma once

#include <string_view>
#include <vector>

namespace ehsteer::experiments {

enum class SourceKind { kThesis, kDatasheet, kFitted, kChoice, kTest, kLabel };

struct KeySource {
  std::string_view key;
  SourceKind kind;
  std::string_view text;
};

/// Every entry, in the registry's order.
const std::vector<KeySource>& KeySources();
/// The entry of `key`, or nullptr.
const KeySource* FindKeySource(std::string_view key);
/// "thesis", "datasheet", "fitted", "choice", "test", "label".
std::string_view ToString(SourceKind kind);

}  // namespace ehsteer::experiments
