#include "apps/can_commands.h"

#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <thread>
#include <utility>

#include "can/can_port.h"
#include "can/decode.h"
#include "can/j1939.h"
#include "can/pcap_reader.h"
#include "can/transport.h"
#include "can/virtual_bus.h"
#include "common/error.h"
#include "common/file.h"

namespace ehsteer::apps {
namespace {

// ---------------------------------------------------------------------------------------------
// The first four bytes of a file, little-endian (0 when shorter): tell a pcap from a candump log.
std::uint32_t MagicOf(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) ThrowConfigError("capture file", path, "cannot be opened");
  std::uint8_t b[4] = {0, 0, 0, 0};
  in.read(reinterpret_cast<char*>(b), 4);
  if (in.gcount() != 4) return 0;
  return std::uint32_t{b[0]} | std::uint32_t{b[1]} << 8 | std::uint32_t{b[2]} << 16 |
         std::uint32_t{b[3]} << 24;
}

// ---------------------------------------------------------------------------------------------
std::string FormatTime(TimeNs t) {
  const char* sign = t < 0 ? "-" : "";
  const TimeNs a = t < 0 ? -t : t;
  return fmt::format("{}{}.{:06d}", sign, a / kNsPerS, (a % kNsPerS) / kNsPerUs);
}

std::string FormatId(const can::Frame& f) {
  return f.extended ? fmt::format("{:08X}", f.id) : fmt::format("{:03X}", f.id);
}

/// Key of a frame in the summary: message name, "(malformed)" or the unknown identifier.
std::string SummaryName(const can::FrameDescription& d) {
  switch (d.kind) {
    case can::FrameKind::kDecoded:
      return d.name;
    case can::FrameKind::kMalformed:
      return d.name + " (malformed)";
    case can::FrameKind::kUnknown:
      break;
  }
  return d.pgn ? fmt::format("unknown PGN {}", *d.pgn)
               : fmt::format("unknown 11-bit 0x{:03X}", d.frame.id);
}

struct MessageCount {
  std::string name;
  std::uint64_t frames = 0;
};

/// Per interface, messages in order of first appearance.
struct InterfaceCounts {
  std::uint64_t frames = 0;
  std::vector<MessageCount> messages;

  void Add(const std::string& name) {
    ++frames;
    for (MessageCount& m : messages) {
      if (m.name == name) {
        ++m.frames;
        return;
      }
    }
    messages.push_back({name, 1});
  }
};

std::string Rate(std::uint64_t frames, double span_s) {
  return span_s > 0.0 ? fmt::format("{:.1f}", static_cast<double>(frames) / span_s) : "-";
}

// ---------------------------------------------------------------------------------------------
// Replay targets.
class ReplayTarget {
 public:
  virtual ~ReplayTarget() = default;
  /// `due_ns`: the frame's due time since the start of the replay.
  virtual bool Send(const can::Frame& frame, TimeNs due_ns) = 0;
  /// After the last frame: lets the transport finish and prints what it knows.
  virtual void Finish(std::ostream& out) = 0;
};

/// An in-process bus with one sending and one counting port. Its time is the due time.
class VirtualTarget final : public ReplayTarget {
 public:
  explicit VirtualTarget(int bit_rate_bps)
      : bus_(Params(bit_rate_bps)), sender_(bus_.Attach()), receiver_(bus_.Attach()) {}

  bool Send(const can::Frame& frame, TimeNs due_ns) override {
    bus_.AdvanceTo(due_ns);
    Drain();
    const bool ok = bus_.Send(sender_, frame, due_ns);
    bus_.AdvanceTo(due_ns);
    return ok;
  }

  void Finish(std::ostream& out) override {
    // An 8-byte frame is at most 160 bits; step until everything queued is on the other side.
    while (!bus_.Idle()) {
      bus_.AdvanceTo(bus_.Now() + 160 * bus_.BitTimeNs());
      Drain();
    }
    Drain();
    const can::BusStats& s = bus_.Stats();
    out << fmt::format(
        "virtual bus ({} kbit/s): {} frames delivered to the receiving port, {} refused "
        "(transmit queue full), {} invalid; bus time {:.3f} s\n",
        bus_.BitRateBps() / 1000, received_, s.tx_overflows, s.invalid_frames,
        ToSeconds(bus_.Now()));
  }

 private:
  static can::VirtualBusParams Params(int bit_rate_bps) {
    can::VirtualBusParams p;
    p.bit_rate_bps = bit_rate_bps;
    p.max_ports = 2;
    p.tx_queue_capacity = 1024;  // a log of two channels merged onto one bus may burst
    p.rx_queue_capacity = 1024;
    return p;
  }

  void Drain() {
    can::Frame f;
    TimeNs t = 0;
    while (bus_.Receive(receiver_, f, t)) ++received_;
  }

  can::VirtualBus bus_;
  int sender_;
  int receiver_;
  std::uint64_t received_ = 0;
};

/// A real transport from can::OpenTransport (SocketCAN, UDP bus).
class TransportTarget final : public ReplayTarget {
 public:
  explicit TransportTarget(std::unique_ptr<can::CanPort> port) : port_(std::move(port)) {}

  bool Send(const can::Frame& frame, TimeNs /*due_ns*/) override {
    // A full kernel queue (a real bus is slower than a log read back to back) is waited out
    // for a moment before the frame counts as failed.
    const auto give_up = std::chrono::steady_clock::now() + kRetryWindow;
    while (!port_->Send(frame, can::MonotonicNowNs())) {
      if (std::chrono::steady_clock::now() >= give_up) return false;
      std::this_thread::sleep_for(kRetryPause);
    }
    return true;
  }

  void Finish(std::ostream& /*out*/) override {}

 private:
  static constexpr std::chrono::milliseconds kRetryWindow{50};
  static constexpr std::chrono::microseconds kRetryPause{200};
  std::unique_ptr<can::CanPort> port_;
};

constexpr int kVirtualDefaultBitRate = 500'000;
/// Longest replay (s, after --speed): 30 days.
constexpr double kMaxReplaySpanS = 30.0 * 86400.0;

std::unique_ptr<ReplayTarget> OpenReplayTarget(const std::string& spec) {
  if (spec == "virtual") return std::make_unique<VirtualTarget>(kVirtualDefaultBitRate);
  if (spec.rfind("virtual:", 0) == 0) {
    const std::string rate = spec.substr(8);
    int bps = 0;
    try {
      std::size_t used = 0;
      bps = std::stoi(rate, &used);
      if (used != rate.size()) bps = 0;
    } catch (const std::exception&) {
      bps = 0;
    }
    if (bps <= 0) ThrowConfigError("--to", spec, "the bit rate after 'virtual:' is not a number");
    return std::make_unique<VirtualTarget>(bps);  // VirtualBus checks the rate
  }
  std::string error;
  std::unique_ptr<can::CanPort> port = can::OpenTransport(spec, &error);  // ConfigError if bad
  if (!port) throw std::runtime_error(fmt::format("cannot open transport {}: {}", spec, error));
  return std::make_unique<TransportTarget>(std::move(port));
}

}  // namespace

// ---------------------------------------------------------------------------------------------
RunRecorder::RunRecorder(const std::string& can_log_path, const std::string& pcap_path,
                         double epoch_s)
    : can_log_path_(can_log_path), pcap_path_(pcap_path) {
  TimeNs epoch_ns = 0;
  if (epoch_s == kNoEpoch) {
    epoch_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                   std::chrono::system_clock::now().time_since_epoch())
                   .count();
  } else {
    RequireInRange("--log-epoch", epoch_s, 0.0, 4294967295.0);
    epoch_ns = SecondsToNs("--log-epoch", epoch_s);
  }
  if (!can_log_path_.empty()) {
    candump_ = std::make_unique<can::CandumpWriter>(can_log_path_, "can", "", epoch_ns);
  }
  if (!pcap_path_.empty()) pcap_ = std::make_unique<can::PcapWriter>(pcap_path_, epoch_ns);
}

std::vector<can::FrameSink*> RunRecorder::Sinks() const {
  std::vector<can::FrameSink*> sinks;
  if (candump_) sinks.push_back(candump_.get());
  if (pcap_) sinks.push_back(pcap_.get());
  return sinks;
}

void RunRecorder::Finish() {
  std::string failed;
  if (candump_) {
    candump_->Flush();
    if (!candump_->Ok()) failed = can_log_path_;
    candump_.reset();
  }
  if (pcap_) {
    pcap_->Flush();
    if (!pcap_->Ok()) failed += (failed.empty() ? "" : ", ") + pcap_path_;
    pcap_.reset();
  }
  if (!failed.empty()) throw std::runtime_error(fmt::format("error writing {}", failed));
}

std::vector<std::string> RunRecorder::Paths() const {
  std::vector<std::string> paths;
  if (!can_log_path_.empty()) paths.push_back(can_log_path_);
  if (!pcap_path_.empty()) paths.push_back(pcap_path_);
  return paths;
}

std::vector<can::CandumpRecord> ReadCaptureFile(const std::string& path) {
  RequireRegularFile("capture file", path, kMaxCaptureFileBytes);  // not a device, FIFO, folder
  const std::uint32_t magic = MagicOf(path);
  if (can::IsPcapMagic(magic)) return can::ReadPcapFile(path);
  if (magic == can::kPcapngMagic) {
    throw ConfigError(fmt::format(
        "{}: pcapng is not supported; convert it with `editcap -F pcap {} out.pcap`", path, path));
  }
  const bool pcap_name = path.size() >= 5 && path.compare(path.size() - 5, 5, ".pcap") == 0;
  if (pcap_name) throw ConfigError(fmt::format("{}: not a pcap file (unknown magic number)", path));
  return can::ReadCandumpLog(path);
}

int CanDecode(const CanDecodeOptions& options, std::ostream& out) {
  const std::vector<can::CandumpRecord> records = ReadCaptureFile(options.file);
  std::map<std::string, InterfaceCounts> counts;
  std::uint64_t malformed = 0;
  std::uint64_t unknown = 0;
  std::size_t shown = 0;
  for (const can::CandumpRecord& r : records) {
    const can::FrameDescription d = can::DecodeFrame(r.frame);
    if (d.kind == can::FrameKind::kMalformed) ++malformed;
    if (d.kind == can::FrameKind::kUnknown) ++unknown;
    counts[r.interface].Add(SummaryName(d));
    if (options.limit < 0 || shown < static_cast<std::size_t>(options.limit)) {
      out << fmt::format("{}  {}  {:>8}  {}\n", FormatTime(r.timestamp), r.interface,
                         FormatId(r.frame), can::FormatDescription(d));
      ++shown;
    }
  }
  if (shown < records.size()) {
    out << fmt::format("... {} more frames not shown (--limit {})\n", records.size() - shown,
                       options.limit);
  }
  double span_s = 0.0;
  if (!records.empty()) {
    const auto [first, last] =
        std::minmax_element(records.begin(), records.end(),
                            [](const auto& a, const auto& b) { return a.timestamp < b.timestamp; });
    span_s = ToSeconds(last->timestamp - first->timestamp);
  }
  out << fmt::format("summary: {} frames in {:.3f} s, {} malformed, {} unknown ({})\n",
                     records.size(), span_s, malformed, unknown, options.file);
  out << fmt::format("  {:<10} {:<46} {:>8} {:>10}\n", "interface", "message", "frames",
                     "frames/s");
  for (const auto& [interface, c] : counts) {
    for (const MessageCount& m : c.messages) {
      out << fmt::format("  {:<10} {:<46} {:>8} {:>10}\n", interface, m.name, m.frames,
                         Rate(m.frames, span_s));
    }
    out << fmt::format("  {:<10} {:<46} {:>8} {:>10}\n", interface, "(all)", c.frames,
                       Rate(c.frames, span_s));
  }
  return 0;
}

int CanReplay(const CanReplayOptions& options, std::ostream& out) {
  if (!options.fast) RequireInRange("--speed", options.speed, 1e-3, 1e6);
  std::vector<can::CandumpRecord> records = ReadCaptureFile(options.file);
  if (!options.interface.empty()) {
    std::erase_if(records, [&](const auto& r) { return r.interface != options.interface; });
    if (records.empty()) {
      ThrowConfigError("--interface", options.interface,
                       fmt::format("no frames of this interface in {}", options.file));
    }
  }
  std::unique_ptr<ReplayTarget> target = OpenReplayTarget(options.transport);

  const TimeNs t0 = records.empty() ? 0 : records.front().timestamp;
  const double scale = options.fast ? 1.0 : 1.0 / options.speed;
  // Due times are TimeNs: a log whose span (at this speed) does not fit is refused up front
  // rather than overflowing or sleeping for centuries.
  for (std::size_t i = 0; i < records.size(); ++i) {
    const double due_s = ToSeconds(records[i].timestamp - t0) * scale;
    if (!(due_s >= -kMaxReplaySpanS && due_s <= kMaxReplaySpanS)) {
      throw ConfigError(fmt::format(
          "{}: frame {} is {:.6g} s after the first{}: the replay would last more than {:g} s",
          options.file, i + 1, ToSeconds(records[i].timestamp - t0),
          options.fast ? "" : fmt::format(" ({:.6g} s at --speed {:g})", due_s, options.speed),
          kMaxReplaySpanS));
    }
  }
  const auto wall_start = std::chrono::steady_clock::now();
  std::uint64_t sent = 0;
  std::uint64_t failed = 0;
  TimeNs due_ns = 0;
  for (const can::CandumpRecord& r : records) {
    // A log merged from two channels may step back by a little; never send before the last.
    const auto logged =
        static_cast<TimeNs>(std::llround(static_cast<double>(r.timestamp - t0) * scale));
    due_ns = std::max(due_ns, logged);
    if (!options.fast) std::this_thread::sleep_until(wall_start + std::chrono::nanoseconds(due_ns));
    if (target->Send(r.frame, due_ns)) {
      ++sent;
    } else {
      ++failed;
    }
  }
  target->Finish(out);
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  const double span_s = records.empty() ? 0.0 : ToSeconds(records.back().timestamp - t0);
  out << fmt::format(
      "replayed {} onto {}: {} frames sent, {} failed, wall time {:.3f} s (log span {:.3f} s, "
      "{})\n",
      options.file, options.transport, sent, failed, wall_s, span_s,
      options.fast ? std::string("--fast") : fmt::format("speed {:g}", options.speed));
  return failed == 0 ? 0 : 1;
}

// ---------------------------------------------------------------------------------------------
CanCommands::CanCommands(CLI::App& app) {
  can_ = app.add_subcommand("can", "decode and replay CAN logs (candump, pcap)");
  can_->require_subcommand(1);

  decode_ = can_->add_subcommand("decode", "print every frame of a candump log or pcap, decoded");
  decode_->add_option("file", decode_options_.file, "candump log or pcap file")->required();
  decode_
      ->add_option("--limit", decode_options_.limit,
                   "print only the first N frames (the summary counts all)")
      ->check(CLI::Validator(
          [](std::string& text) {
            std::size_t used = 0;
            long n = -1;
            try {
              n = std::stol(text, &used);
            } catch (const std::exception&) {
              used = 0;
            }
            return used == text.size() && n >= 0 ? std::string()
                                                 : "expected a number >= 0, got " + text;
          },
          "N >= 0"));

  replay_ = can_->add_subcommand("replay", "send the frames of a log onto a transport");
  replay_->add_option("file", replay_options_.file, "candump log (or pcap)")->required();
  auto* speed = replay_->add_option("--speed", replay_options_.speed,
                                    "time scale: 2 = twice as fast as logged (default 1)");
  auto* fast = replay_->add_flag("--fast", replay_options_.fast, "as fast as possible");
  speed->excludes(fast);
  replay_
      ->add_option("--to", replay_options_.transport,
                   "virtual[:BITRATE], socketcan:IFACE or udp:HOST:LOCAL,PEER[,PEER...]")
      ->required();
  replay_->add_option("--interface", replay_options_.interface,
                      "replay only the frames of this interface (e.g. can2)");
}

bool CanCommands::Selected() const { return can_ != nullptr && can_->parsed(); }

int CanCommands::Run(std::ostream& out) const {
  if (decode_->parsed()) return CanDecode(decode_options_, out);
  if (replay_->parsed()) return CanReplay(replay_options_, out);
  return 2;
}

}  // namespace ehsteer::apps
