// The scenario loader (experiments/scenario.h) with --set, on arbitrary text. The input is a
// scenario file; its lines that start with "--set " are taken out and applied afterwards as
// --set assignments (ApplySettings), as `ehsteer run FILE --set ...` does.
// Properties: no crash, hang or undefined behaviour; bad input is a ConfigError and nothing else
// escapes; an accepted scenario validates, and its repetitions' configurations too.
#include <string>
#include <string_view>
#include <vector>

#include "common/error.h"
#include "experiments/scenario.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace ehsteer;
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  std::string text;
  std::vector<std::string> settings;
  constexpr std::string_view kSet = "--set ";
  for (std::size_t start = 0; start < input.size();) {
    std::size_t end = input.find('\n', start);
    if (end == std::string_view::npos) end = input.size();
    const std::string_view line = input.substr(start, end - start);
    start = end + 1;
    if (line.substr(0, kSet.size()) == kSet) {
      settings.emplace_back(line.substr(kSet.size()));
    } else {
      text.append(line);
      text.push_back('\n');
    }
  }
  try {
    experiments::Scenario s = experiments::ParseScenario(text, "fuzz.toml");
    experiments::ApplySettings(s, settings);
    s.sim.Validate();
    for (int i = 0; i < s.repetitions; ++i) experiments::RepetitionConfig(s, i).Validate();
  } catch (const ConfigError&) {
  }
  return 0;
}
