// Linux can-utils `candump -l` log files, one frame per line:
//   (1700000000.000000) can0 0CFE3080#7DFF31FFFFFFFFFF
// "(seconds.microseconds) interface id#data": a 29-bit id is written as 8 hex digits, an 11-bit
// id as 3 (that is how the reader tells them apart), data as 0..8 bytes of 2 hex digits.
// Timestamps are TimeNs since the epoch (or since simulation start); writing truncates to the
// microsecond like the kernel's timeval and zero-pads the seconds to 10 digits as candump does.
// The reader accepts 1..9 fraction digits and rejects everything else it does not understand
// (remote frames "#R", CAN FD "##", DLC codes "_9", error-flag ids), naming the line and the
// reason; blank lines are skipped. An interface name is 1..15 printable ASCII characters without
// '/'; a line is at most kMaxCandumpLineBytes (a classic frame needs under 60). The reader opens
// only regular files of at most kMaxCaptureFileBytes (common/file.h): a device or FIFO is refused.
#pragma once

#include <cstdio>
#include <string>
#include <string_view>
#include <vector>

#include "can/frame.h"
#include "can/frame_sink.h"
#include "can/time_order.h"
#include "common/time.h"

namespace ehsteer::can {

inline constexpr std::size_t kMaxCandumpLineBytes = 256;

struct CandumpRecord {
  TimeNs timestamp = 0;
  std::string interface;
  Frame frame;

  friend bool operator==(const CandumpRecord&, const CandumpRecord&) = default;
};

/// "(1700000000.000000) can0 0CFE3080#7DFF31FFFFFFFFFF" without the newline. Needs t >= 0.
std::string FormatCandumpLine(TimeNs timestamp, std::string_view interface, const Frame& frame);

struct CandumpParseResult {
  bool ok = false;
  CandumpRecord record;
  const char* reason = "";  ///< static string; empty when ok
};
CandumpParseResult ParseCandumpLine(std::string_view line);

/// Appends lines to a file. Also a FrameSink: a bus channel n is written as interface
/// "<prefix><n>" unless a fixed interface name is given. As a sink it merges the channels in
/// time order (TimeOrderBuffer: frames are held 20 ms of bus time, the rest written by Flush)
/// and writes epoch_ns + the bus time, so a run's log carries wall-clock times like candump's
/// (tools treat second 0 specially). Write() writes at once, as given. Write errors never throw
/// on the frame path; they are remembered in Ok().
class CandumpWriter : public FrameSink {
 public:
  /// Throws ConfigError if the file cannot be created.
  explicit CandumpWriter(const std::string& path, std::string interface_prefix = "can",
                         std::string fixed_interface = "", TimeNs epoch_ns = 0);
  ~CandumpWriter() override;
  CandumpWriter(const CandumpWriter&) = delete;
  CandumpWriter& operator=(const CandumpWriter&) = delete;

  void Write(TimeNs timestamp, std::string_view interface, const Frame& frame);
  void OnFrame(const Frame& frame, TimeNs timestamp, int channel) override;
  /// Writes the frames still held, then flushes the file.
  void Flush();
  bool Ok() const { return ok_; }
  /// Sink frames that arrived too late to be ordered (see TimeOrderBuffer); 0 in simulation.
  std::uint64_t ReorderMoved() const { return order_.moved(); }

 private:
  void WriteEntry(const TimeOrderBuffer::Entry& e);

  std::FILE* file_ = nullptr;
  std::string prefix_;
  std::string fixed_interface_;
  TimeNs epoch_ns_ = 0;
  TimeOrderBuffer order_;
  bool ok_ = true;
};

/// Reads a log line by line.
class CandumpReader {
 public:
  enum class Status { kRecord, kEnd, kError };
  struct Result {
    Status status = Status::kEnd;
    CandumpRecord record;  ///< valid for kRecord
    int line_number = 0;   ///< 1-based line of the record or of the error
    const char* reason = "";
  };

  /// Throws ConfigError if the file cannot be opened.
  explicit CandumpReader(const std::string& path);
  ~CandumpReader();
  CandumpReader(const CandumpReader&) = delete;
  CandumpReader& operator=(const CandumpReader&) = delete;

  Result Next();

 private:
  std::FILE* file_ = nullptr;
  int line_number_ = 0;
  std::string line_;
};

/// Whole file; throws ConfigError "<path>:<line>: <reason>" at the first malformed line.
std::vector<CandumpRecord> ReadCandumpLog(const std::string& path);

}  // namespace ehsteer::can
