// A CAN bus shared by processes on one machine: every participant is a UdpBusPort bound to its
// own UDP port on a loopback address, and sends each frame as one cannelloni datagram to every
// peer port (a full mesh, unicast). See docs/can.md "UDP bus" for the wire format and why not
// multicast.
//
// Wire format (cannelloni UDP format version 2, all multi-byte fields big-endian):
//   header  version(1) = 2 | op code(1) = 0 (DATA) | sequence(1) | count(2)
//   entry   can_id(4) with the <linux/can.h> flags (0x80000000 = 29-bit) | len(1) | data(len)
//           len bit 7 set = CAN FD: a flags byte follows len; RTR entries carry no data.
// Sending: one frame per datagram, sequence +1 (mod 256) per Send, the same datagram to every
// peer. Receiving accepts any number of entries per datagram (cannelloni aggregates); CAN FD,
// remote and error entries are valid but not representable in Frame: skipped and counted.
// A datagram that is too short, has another version or op code, a classic entry with len > 8,
// a standard id wider than 11 bits, a truncated entry or bytes after the last entry is
// malformed: dropped whole and counted (cannelloni itself tolerates trailing bytes; we do not).
//
// I/O path (never throws, allocates nothing after Open):
//  - Send(frame, now): `now` is unused. False when the frame is invalid (DLC > 8, id too wide)
//    or when the datagram could not be queued to at least one peer (EAGAIN/ENOBUFS counted in
//    send_would_block, anything else in send_errors). A peer that is not running is not an
//    error: UDP on loopback drops the datagram silently, as a CAN frame nobody listens to.
//  - Receive(frame, timestamp): next frame, false when nothing is pending. The timestamp is
//    CLOCK_MONOTONIC ns when the datagram was read (all frames of one datagram share it). At
//    most kMaxDatagramsPerReceive datagrams are consumed per call, so garbage cannot stall it.
//  - Only datagrams whose source address AND port are a configured peer are read: anything else
//    (another local process that found the port) is dropped unparsed and counted in
//    unknown_source_datagrams (non-loopback sources in foreign_datagrams). A peer is known by
//    its bound port, which is why every participant binds a fixed port and sends from it.
//  - Sequence numbers from configured peers are checked; a jump is counted in sequence_gaps
//    (lost or reordered datagrams), the frames are still delivered.
// Configuration: only IPv4 loopback (127.0.0.0/8, or "localhost") is accepted; anything else
// throws ConfigError naming the field and the value, as do port 0 peers, a peer equal to the
// local port and duplicates. The local port is bound exclusively (no SO_REUSEADDR/PORT), so two
// participants configured with the same port fail loudly at Open instead of sharing datagrams.
#pragma once

#include <netinet/in.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "can/can_port.h"
#include "can/frame.h"
#include "common/time.h"

namespace ehsteer::can {

inline constexpr std::uint8_t kCannelloniVersion = 2;
inline constexpr std::uint8_t kCannelloniOpData = 0;
inline constexpr std::size_t kCannelloniHeaderBytes = 5;
inline constexpr std::size_t kCannelloniEntryHeaderBytes = 5;    ///< can_id + len
inline constexpr std::uint8_t kCannelloniFdFlag = 0x80;          ///< in len
inline constexpr std::uint32_t kCannelloniEffFlag = 0x80000000;  ///< CAN_EFF_FLAG
inline constexpr std::uint32_t kCannelloniRtrFlag = 0x40000000;  ///< CAN_RTR_FLAG
inline constexpr std::uint32_t kCannelloniErrFlag = 0x20000000;  ///< CAN_ERR_FLAG
/// A datagram carrying one classic frame with 8 data bytes.
inline constexpr std::size_t kCannelloniMaxSingleFrameBytes =
    kCannelloniHeaderBytes + kCannelloniEntryHeaderBytes + 8;

/// Writes a DATA datagram with `frames` into `out`; returns its size, or 0 when a frame is
/// invalid (DLC > 8, id too wide), there are more than 65535 frames or `out` is too small.
std::size_t EncodeCannelloni(std::span<const Frame> frames, std::uint8_t sequence,
                             std::span<std::uint8_t> out);

/// Validates a whole datagram, then yields its classic data frames one by one. Holds a view of
/// the bytes: they must stay unchanged while Next() is used. Never allocates or throws.
class CannelloniReader {
 public:
  /// False (and reason()) when malformed; then Next() yields nothing.
  bool Parse(std::span<const std::uint8_t> datagram);
  /// Next classic data frame (bytes past the DLC 0xFF); false at the end. Skips CAN FD, remote
  /// and error entries.
  bool Next(Frame& frame);

  std::uint8_t sequence() const { return sequence_; }
  std::uint16_t count() const { return count_; }
  /// CAN FD / remote / error entries in the datagram (known after Parse).
  int unsupported() const { return unsupported_; }
  const char* reason() const { return reason_; }

 private:
  std::span<const std::uint8_t> bytes_;
  std::size_t cursor_ = 0;
  std::uint16_t remaining_ = 0;
  std::uint16_t count_ = 0;
  std::uint8_t sequence_ = 0;
  int unsupported_ = 0;
  const char* reason_ = "";
};

struct UdpBusParams {
  std::string host = "127.0.0.1";  ///< IPv4 loopback only
  std::uint16_t local_port = 0;    ///< 0: the kernel picks one (tests); see LocalPort()
  std::vector<std::uint16_t> peer_ports;
};

struct UdpBusStats {
  std::uint64_t frames_sent = 0;
  std::uint64_t datagrams_sent = 0;    ///< one per peer per frame
  std::uint64_t send_would_block = 0;  ///< EAGAIN / ENOBUFS
  std::uint64_t send_errors = 0;       ///< other sendto failures (see last_errno)
  std::uint64_t tx_invalid = 0;        ///< DLC > 8 or id too wide
  std::uint64_t datagrams_received = 0;
  std::uint64_t frames_received = 0;
  std::uint64_t malformed_datagrams = 0;
  std::uint64_t unsupported_frames = 0;  ///< CAN FD, remote and error entries skipped
  std::uint64_t foreign_datagrams = 0;   ///< from a non-loopback source: dropped
  /// From a loopback address and port that is not a configured peer: dropped unread.
  std::uint64_t unknown_source_datagrams = 0;
  std::uint16_t last_unknown_source_port = 0;
  std::uint64_t sequence_gaps = 0;
  std::uint64_t rx_errors = 0;
  int last_errno = 0;
  const char* last_malformed_reason = "";
};

class UdpBusPort final : public CanPort {
 public:
  static constexpr int kMaxDatagramsPerReceive = 64;
  static constexpr std::size_t kReceiveBufferBytes = 65536;

  /// Throws ConfigError for a non-loopback host or bad ports; returns nullptr with *error set
  /// when the socket cannot be created or bound (e.g. the port is in use).
  static std::unique_ptr<UdpBusPort> Open(const UdpBusParams& params, std::string* error);

  ~UdpBusPort() override;
  UdpBusPort(const UdpBusPort&) = delete;
  UdpBusPort& operator=(const UdpBusPort&) = delete;

  bool Send(const Frame& frame, TimeNs now) override;
  bool Receive(Frame& frame, TimeNs& timestamp) override;

  /// Adds a peer at configuration time (e.g. when both ends used port 0); same rules as the
  /// params, throws ConfigError.
  void AddPeer(std::uint16_t port);

  std::uint16_t LocalPort() const { return local_port_; }
  /// Bound address as the kernel reports it (getsockname), dotted quad.
  std::string LocalAddress() const;
  const std::vector<std::uint16_t>& PeerPorts() const { return peer_ports_; }
  const UdpBusStats& Stats() const { return stats_; }

 private:
  struct Peer {
    sockaddr_in address{};
    bool seen = false;
    std::uint8_t last_sequence = 0;
  };

  UdpBusPort(int fd, in_addr host) : fd_(fd), host_(host), rx_buffer_(kReceiveBufferBytes) {}
  bool ReadDatagram(TimeNs& read_time);
  bool IsPeer(const sockaddr_in& source) const;
  void CheckSequence(const sockaddr_in& source, std::uint8_t sequence);

  int fd_ = -1;
  in_addr host_{};
  std::uint16_t local_port_ = 0;
  std::vector<std::uint16_t> peer_ports_;
  std::vector<Peer> peers_;
  std::uint8_t sequence_ = 0;
  std::vector<std::uint8_t> rx_buffer_;
  CannelloniReader reader_;
  bool reading_ = false;  ///< reader_ holds frames of the last datagram
  TimeNs datagram_time_ = 0;
  std::array<std::uint8_t, kCannelloniMaxSingleFrameBytes> tx_buffer_{};
  UdpBusStats stats_;
};

/// For status lines: "rx-rejected N (not a peer) rx-malformed M" of a UdpBusPort (N counts
/// datagrams from non-peers and non-loopback sources); "" for any other port.
std::string ReceiveCountersText(const CanPort& port);

/// Parses "127.0.0.1" / "localhost" (or any 127.x.y.z) into an address; throws ConfigError
/// naming `field` for anything that is not IPv4 loopback.
in_addr ParseLoopbackHost(const std::string& field, const std::string& host);

}  // namespace ehsteer::can
