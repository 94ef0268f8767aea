// The candump log reader (can/candump_log.h) on arbitrary text.
// Properties: no crash or undefined behaviour; each line either parses or gives a reason; a
// parsed line formatted again (FormatCandumpLine) parses to the same record, its timestamp
// truncated to the microsecond (candump's resolution); and the file reader (ReadCandumpLog)
// returns exactly the records of the non-blank lines, or a ConfigError "<path>:<line>: why"
// naming the first line that does not parse.
#include <unistd.h>

#include <cstdio>
#include <string>
#include <string_view>
#include <vector>

#include <fmt/format.h>

#include "can/candump_log.h"
#include "common/error.h"
#include "fuzz_support.h"

namespace {

/// The log file ReadCandumpLog reads: in memory (tmpfs) where there is one.
const std::string& ScratchPath() {
  static const std::string path = fmt::format(
      "{}/ehsteer_candump_fuzz_{}.log", ::access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp",
      ::getpid());
  return path;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace ehsteer;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  std::vector<can::CandumpRecord> expected;
  int first_error_line = 0;
  int line_number = 0;
  for (std::size_t start = 0; start < text.size();) {
    std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = text.substr(start, end - start);
    start = end + 1;
    ++line_number;
    if (line.find_first_not_of(" \t\r") == std::string_view::npos) continue;
    const can::CandumpParseResult r = can::ParseCandumpLine(line);
    if (!r.ok) {
      EHSTEER_FUZZ_CHECK(r.reason[0] != '\0', "line rejected without a reason");
      if (first_error_line == 0) first_error_line = line_number;
      continue;
    }
    const std::string formatted =
        can::FormatCandumpLine(r.record.timestamp, r.record.interface, r.record.frame);
    const can::CandumpParseResult again = can::ParseCandumpLine(formatted);
    EHSTEER_FUZZ_CHECK(again.ok, fmt::format("'{}' formatted as '{}' does not parse: {}", line,
                                             formatted, again.reason));
    can::CandumpRecord truncated = r.record;
    truncated.timestamp = truncated.timestamp / kNsPerUs * kNsPerUs;
    EHSTEER_FUZZ_CHECK(again.record == truncated,
                       fmt::format("'{}' formatted as '{}' parses to another record", line,
                                   formatted));
    if (first_error_line == 0) expected.push_back(r.record);
  }

  std::FILE* file = std::fopen(ScratchPath().c_str(), "wb");
  EHSTEER_FUZZ_CHECK(file != nullptr, "cannot write " + ScratchPath());
  std::fwrite(data, 1, size, file);
  std::fclose(file);
  try {
    const std::vector<can::CandumpRecord> records = can::ReadCandumpLog(ScratchPath());
    EHSTEER_FUZZ_CHECK(first_error_line == 0,
                       fmt::format("ReadCandumpLog accepts a log whose line {} does not parse",
                                   first_error_line));
    EHSTEER_FUZZ_CHECK(records == expected, "ReadCandumpLog disagrees with the line parser");
  } catch (const ConfigError& e) {
    const std::string prefix = fmt::format("{}:{}: ", ScratchPath(), first_error_line);
    EHSTEER_FUZZ_CHECK(first_error_line != 0 && std::string(e.what()).rfind(prefix, 0) == 0,
                       fmt::format("ReadCandumpLog error '{}', expected one at line {}", e.what(),
                                   first_error_line));
  }
  return 0;
}
