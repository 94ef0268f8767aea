#include "can/candump_log.h"

#include <fmt/format.h>

#include <cerrno>
#include <cstring>
#include <utility>

#include "can/j1939.h"
#include "common/error.h"
#include "common/file.h"

namespace ehsteer::can {
namespace {

// Linux IFNAMSIZ is 16 including the terminating NUL.
constexpr std::size_t kMaxInterfaceLength = 15;
// Largest whole second whose nanoseconds (plus a fraction) still fit an int64 TimeNs.
constexpr std::int64_t kMaxSeconds = 9'223'372'035;

int HexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

bool IsBlank(char c) { return c == ' ' || c == '\t' || c == '\r'; }

/// Formats into `out` without touching the heap; returns the length.
std::size_t FormatLine(char* out, std::size_t size, TimeNs t, std::string_view interface,
                       const Frame& f) {
  EHSTEER_CHECK(t >= 0);
  char* cursor = out;
  const auto left = [&] { return size - static_cast<std::size_t>(cursor - out); };
  const auto sec = t / kNsPerS;
  const auto usec = (t % kNsPerS) / kNsPerUs;
  cursor = fmt::format_to_n(cursor, left(), "({:010d}.{:06d}) {} ", sec, usec, interface).out;
  cursor = f.extended ? fmt::format_to_n(cursor, left(), "{:08X}#", f.id & kExtendedIdMask).out
                      : fmt::format_to_n(cursor, left(), "{:03X}#", f.id & kStandardIdMask).out;
  const int bytes = f.dlc > 8 ? 8 : f.dlc;
  for (int i = 0; i < bytes; ++i) {
    cursor = fmt::format_to_n(cursor, left(), "{:02X}", f.data[static_cast<std::size_t>(i)]).out;
  }
  return static_cast<std::size_t>(cursor - out);
}

CandumpParseResult Fail(const char* reason) {
  CandumpParseResult r;
  r.reason = reason;
  return r;
}

}  // namespace

std::string FormatCandumpLine(TimeNs timestamp, std::string_view interface, const Frame& frame) {
  char buf[128];
  const std::size_t n = FormatLine(buf, sizeof(buf), timestamp, interface, frame);
  return std::string(buf, std::min(n, sizeof(buf)));
}

CandumpParseResult ParseCandumpLine(std::string_view line) {
  std::size_t pos = 0;
  const auto at = [&](std::size_t i) { return i < line.size() ? line[i] : '\0'; };

  // "(seconds.fraction)"
  if (at(pos) != '(') return Fail("expected '(' opening the timestamp");
  ++pos;
  std::int64_t seconds = 0;
  int digits = 0;
  while (at(pos) >= '0' && at(pos) <= '9') {
    if (++digits > 10) return Fail("timestamp seconds longer than 10 digits");
    seconds = seconds * 10 + (at(pos) - '0');
    ++pos;
  }
  if (digits == 0) return Fail("timestamp has no seconds digits");
  if (seconds > kMaxSeconds) return Fail("timestamp beyond the range of TimeNs");
  if (at(pos) != '.') return Fail("expected '.' in the timestamp");
  ++pos;
  std::int64_t fraction_ns = 0;
  int fraction_digits = 0;
  while (at(pos) >= '0' && at(pos) <= '9') {
    if (++fraction_digits > 9) return Fail("timestamp fraction longer than 9 digits");
    fraction_ns = fraction_ns * 10 + (at(pos) - '0');
    ++pos;
  }
  if (fraction_digits == 0) return Fail("timestamp has no fraction digits");
  for (int i = fraction_digits; i < 9; ++i) fraction_ns *= 10;
  if (at(pos) != ')') return Fail("expected ')' closing the timestamp");
  ++pos;

  // " interface "
  if (!IsBlank(at(pos))) return Fail("expected a space after the timestamp");
  while (IsBlank(at(pos))) ++pos;
  const std::size_t if_start = pos;
  while (pos < line.size() && !IsBlank(line[pos])) ++pos;
  if (pos == if_start) return Fail("missing interface name");
  if (pos - if_start > kMaxInterfaceLength) return Fail("interface name longer than 15 chars");
  const std::string_view interface = line.substr(if_start, pos - if_start);
  // A Linux interface name: printable ASCII without '/' (a terminal escape must not reach
  // whoever prints the log).
  for (const char c : interface) {
    if (c <= ' ' || c > '~' || c == '/') return Fail("interface name holds a control, non-ASCII or '/' character");
  }
  if (!IsBlank(at(pos))) return Fail("missing frame after the interface name");
  while (IsBlank(at(pos))) ++pos;

  // "id#data"
  const std::size_t id_start = pos;
  std::uint32_t id = 0;
  while (HexValue(at(pos)) >= 0) {
    if (pos - id_start >= 8) return Fail("identifier longer than 8 hex digits");
    id = id << 4 | static_cast<std::uint32_t>(HexValue(at(pos)));
    ++pos;
  }
  const std::size_t id_digits = pos - id_start;
  if (at(pos) != '#') return Fail("expected '#' after the identifier");
  ++pos;
  Frame frame;
  if (id_digits == 3) {
    if (id > kStandardIdMask) return Fail("11-bit identifier above 0x7FF");
    frame.extended = false;
  } else if (id_digits == 8) {
    if (id > kExtendedIdMask) return Fail("identifier above 29 bits (error or flag bits)");
    frame.extended = true;
  } else {
    return Fail("identifier must have 3 (11-bit) or 8 (29-bit) hex digits");
  }
  frame.id = id;
  if (at(pos) == '#') return Fail("CAN FD frames are not supported");
  if (at(pos) == 'R' || at(pos) == 'r') return Fail("remote frames are not supported");
  std::uint8_t dlc = 0;
  while (HexValue(at(pos)) >= 0) {
    if (HexValue(at(pos + 1)) < 0) return Fail("odd number of data hex digits");
    if (dlc == 8) return Fail("more than 8 data bytes");
    frame.data[dlc++] = static_cast<std::uint8_t>(HexValue(at(pos)) << 4 | HexValue(at(pos + 1)));
    pos += 2;
  }
  frame.dlc = dlc;
  while (IsBlank(at(pos))) ++pos;
  if (pos != line.size()) {
    return Fail(at(pos) == '_' ? "DLC codes above 8 are not supported"
                               : "unexpected characters after the data");
  }

  CandumpParseResult r;
  r.ok = true;
  r.record.timestamp = seconds * kNsPerS + fraction_ns;
  r.record.interface = std::string(interface);
  r.record.frame = frame;
  return r;
}

// ---------------------------------------------------------------------------------------------
CandumpWriter::CandumpWriter(const std::string& path, std::string interface_prefix,
                             std::string fixed_interface, TimeNs epoch_ns)
    : prefix_(std::move(interface_prefix)),
      fixed_interface_(std::move(fixed_interface)),
      epoch_ns_(epoch_ns) {
  if (epoch_ns < 0) ThrowConfigError("candump epoch_ns", std::to_string(epoch_ns), "must be >= 0");
  file_ = std::fopen(path.c_str(), "w");
  if (file_ == nullptr) ThrowConfigError("candump path", path, std::strerror(errno));
}

CandumpWriter::~CandumpWriter() {
  if (file_ != nullptr) {
    order_.Drain([this](const TimeOrderBuffer::Entry& e) { WriteEntry(e); });
    std::fclose(file_);
  }
}

void CandumpWriter::Write(TimeNs timestamp, std::string_view interface, const Frame& frame) {
  char buf[128];
  std::size_t n = FormatLine(buf, sizeof(buf) - 1, timestamp, interface, frame);
  n = std::min(n, sizeof(buf) - 2);
  buf[n++] = '\n';
  if (std::fwrite(buf, 1, n, file_) != n) ok_ = false;
}

void CandumpWriter::OnFrame(const Frame& frame, TimeNs timestamp, int channel) {
  order_.Push(frame, timestamp, channel, [this](const TimeOrderBuffer::Entry& e) { WriteEntry(e); });
}

void CandumpWriter::WriteEntry(const TimeOrderBuffer::Entry& e) {
  const TimeNs t = epoch_ns_ + e.timestamp;
  if (!fixed_interface_.empty()) {
    Write(t, fixed_interface_, e.frame);
    return;
  }
  char name[32];
  const auto r = fmt::format_to_n(name, sizeof(name), "{}{}", prefix_, e.channel);
  Write(t, std::string_view(name, std::min<std::size_t>(r.size, sizeof(name))), e.frame);
}

void CandumpWriter::Flush() {
  order_.Drain([this](const TimeOrderBuffer::Entry& e) { WriteEntry(e); });
  if (std::fflush(file_) != 0) ok_ = false;
}

// ---------------------------------------------------------------------------------------------
CandumpReader::CandumpReader(const std::string& path) {
  RequireRegularFile("candump path", path, kMaxCaptureFileBytes);
  file_ = std::fopen(path.c_str(), "r");
  if (file_ == nullptr) ThrowConfigError("candump path", path, std::strerror(errno));
}

CandumpReader::~CandumpReader() {
  if (file_ != nullptr) std::fclose(file_);
}

CandumpReader::Result CandumpReader::Next() {
  while (true) {
    line_.clear();
    int c = 0;
    bool got_any = false;
    bool too_long = false;
    while ((c = std::fgetc(file_)) != EOF && c != '\n') {
      got_any = true;
      if (line_.size() < kMaxCandumpLineBytes) {
        line_.push_back(static_cast<char>(c));
      } else {
        too_long = true;  // read on to the line's end, keep nothing more
        break;
      }
    }
    if (c == EOF && !got_any) return Result{Status::kEnd, {}, line_number_, ""};
    ++line_number_;
    if (too_long) return Result{Status::kError, {}, line_number_, "line longer than 256 bytes"};
    const bool blank = line_.find_first_not_of(" \t\r") == std::string::npos;
    if (blank) continue;
    CandumpParseResult parsed = ParseCandumpLine(line_);
    if (!parsed.ok) return Result{Status::kError, {}, line_number_, parsed.reason};
    return Result{Status::kRecord, std::move(parsed.record), line_number_, ""};
  }
}

std::vector<CandumpRecord> ReadCandumpLog(const std::string& path) {
  CandumpReader reader(path);
  std::vector<CandumpRecord> records;
  while (true) {
    CandumpReader::Result r = reader.Next();
    if (r.status == CandumpReader::Status::kEnd) return records;
    if (r.status == CandumpReader::Status::kError) {
      throw ConfigError(fmt::format("{}:{}: {}", path, r.line_number, r.reason));
    }
    records.push_back(std::move(r.record));
  }
}

}  // namespace ehsteer::can
