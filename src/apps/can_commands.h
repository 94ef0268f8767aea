// The CAN side of the command line (README "The command line"):
//   ehsteer run FILE --can-log FILE.log --pcap FILE.pcap   (RunRecorder: the frame sinks)
//   ehsteer can decode FILE [--limit N]
//   ehsteer can replay FILE [--speed X | --fast] --to TRANSPORT [--interface NAME]
//
// decode: reads a candump log or a pcap (LINKTYPE_CAN_SOCKETCAN; told apart by the file's first
//   bytes, not its name) and prints one line per frame - time (s), interface ("pcap" for a pcap,
//   which has no channel), identifier as candump writes it, can::DescribeFrame() - then the
//   count and rate (frames/s over the file's time span) of every message per interface.
// replay: sends the frames of a log onto a transport at their logged times, scaled by 1/X
//   (--fast: back to back). Frame i is due at (t_i - t_0) / X after the start, never before
//   frame i-1. Transport "virtual" (or "virtual:BITRATE", default 500000) is an in-process
//   VirtualBus with one receiving port that counts what it gets; its bus time is the due time,
//   so its timing is exact whatever the wall clock does. Any other spec goes to
//   can::OpenTransport (socketcan:IFACE, udp:HOST:LOCAL,PEER...); a send the kernel refuses
//   (queue full) is retried for up to 50 ms before it counts as a failure.
// Exit codes as main.cc: 2 for bad input (unreadable or malformed file, naming the file and the
// line or record: thrown as ConfigError), 1 when a transport cannot be opened or a replay had
// send failures, 0 otherwise.
#pragma once

#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "can/candump_log.h"
#include "can/frame_sink.h"
#include "can/pcap_writer.h"

namespace CLI {
class App;
}

namespace ehsteer::apps {

/// The files of `ehsteer run --can-log/--pcap`: every frame of both channels, candump
/// interfaces can1 and can2; the pcap holds both channels in one file (pcap has no channel).
/// Frames of both channels are in time order; a frame at simulated time t is stamped
/// epoch + t: epoch is the wall clock when the recorder was made (the run's start), or
/// `--log-epoch` (kNoEpoch: the clock) for files that must come out the same on every run.
class RunRecorder {
 public:
  static constexpr double kNoEpoch = -1.0;
  /// Creates the files whose path is not empty; ConfigError naming a path that cannot be created
  /// or an epoch_s outside [0, 4294967295] (pcap's seconds field).
  RunRecorder(const std::string& can_log_path, const std::string& pcap_path,
              double epoch_s = kNoEpoch);
  /// Sinks to add to RunOptions::frame_sinks; valid while this object lives.
  std::vector<can::FrameSink*> Sinks() const;
  /// Flushes and closes the files; std::runtime_error naming a file that could not be written.
  void Finish();
  /// The paths being written, for the "wrote ..." line.
  std::vector<std::string> Paths() const;

 private:
  std::string can_log_path_;
  std::string pcap_path_;
  std::unique_ptr<can::CandumpWriter> candump_;
  std::unique_ptr<can::PcapWriter> pcap_;
};

/// Every frame of a candump log or a pcap file, in file order. ConfigError "<path>:<line>: why"
/// (candump) or "<path>: record <n>: why" (pcap) at the first malformed entry.
std::vector<can::CandumpRecord> ReadCaptureFile(const std::string& path);

struct CanDecodeOptions {
  std::string file;
  int limit = -1;  ///< frames printed before the summary; negative = all
};
int CanDecode(const CanDecodeOptions& options, std::ostream& out);

struct CanReplayOptions {
  std::string file;
  std::string transport;  ///< "virtual", "virtual:BITRATE" or a can::OpenTransport spec
  double speed = 1.0;     ///< > 0; 2 = twice as fast as logged
  bool fast = false;      ///< ignore the logged timing
  std::string interface;  ///< replay only this interface's frames; empty = all
};
int CanReplay(const CanReplayOptions& options, std::ostream& out);

/// Registers `can decode` and `can replay` on the application.
class CanCommands {
 public:
  explicit CanCommands(CLI::App& app);
  /// True when the parsed command line selected one of them.
  bool Selected() const;
  /// Runs the selected one; ConfigError for bad input.
  int Run(std::ostream& out) const;

 private:
  CLI::App* can_ = nullptr;
  CLI::App* decode_ = nullptr;
  CLI::App* replay_ = nullptr;
  CanDecodeOptions decode_options_;
  CanReplayOptions replay_options_;
};

}  // namespace ehsteer::apps
