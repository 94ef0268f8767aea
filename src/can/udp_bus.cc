#include "can/udp_bus.h"

#include <arpa/inet.h>
#include <fmt/format.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <utility>

#include "can/j1939.h"
#include "can/transport.h"
#include "common/error.h"

namespace ehsteer::can {
namespace {

constexpr std::uint8_t kClassicMaxLen = 8;
constexpr std::uint8_t kFdMaxLen = 64;
constexpr std::uint32_t kFlagMask = kCannelloniEffFlag | kCannelloniRtrFlag | kCannelloniErrFlag;

std::uint32_t ReadBe32(const std::uint8_t* p) {
  return std::uint32_t{p[0]} << 24 | std::uint32_t{p[1]} << 16 | std::uint32_t{p[2]} << 8 | p[3];
}

void WriteBe32(std::uint8_t* p, std::uint32_t v) {
  p[0] = static_cast<std::uint8_t>(v >> 24);
  p[1] = static_cast<std::uint8_t>(v >> 16);
  p[2] = static_cast<std::uint8_t>(v >> 8);
  p[3] = static_cast<std::uint8_t>(v);
}

bool IsLoopback(in_addr a) { return (ntohl(a.s_addr) >> 24) == 127; }

void SetError(std::string* error, std::string text) {
  if (error != nullptr) *error = std::move(text);
}

}  // namespace

std::size_t EncodeCannelloni(std::span<const Frame> frames, std::uint8_t sequence,
                             std::span<std::uint8_t> out) {
  if (frames.size() > 0xFFFF) return 0;
  std::size_t size = kCannelloniHeaderBytes;
  for (const Frame& f : frames) {
    const std::uint32_t limit = f.extended ? kExtendedIdMask : kStandardIdMask;
    if (f.dlc > kClassicMaxLen || f.id > limit) return 0;
    size += kCannelloniEntryHeaderBytes + f.dlc;
  }
  if (size > out.size()) return 0;

  std::uint8_t* p = out.data();
  p[0] = kCannelloniVersion;
  p[1] = kCannelloniOpData;
  p[2] = sequence;
  p[3] = static_cast<std::uint8_t>(frames.size() >> 8);
  p[4] = static_cast<std::uint8_t>(frames.size());
  p += kCannelloniHeaderBytes;
  for (const Frame& f : frames) {
    WriteBe32(p, f.extended ? (f.id | kCannelloniEffFlag) : f.id);
    p[4] = f.dlc;
    std::memcpy(p + kCannelloniEntryHeaderBytes, f.data.data(), f.dlc);
    p += kCannelloniEntryHeaderBytes + f.dlc;
  }
  return size;
}

bool CannelloniReader::Parse(std::span<const std::uint8_t> datagram) {
  bytes_ = {};
  cursor_ = 0;
  remaining_ = 0;
  count_ = 0;
  sequence_ = 0;
  unsupported_ = 0;
  reason_ = "";
  const auto reject = [this](const char* why) {
    reason_ = why;
    return false;
  };

  if (datagram.size() < kCannelloniHeaderBytes) return reject("shorter than the 5-byte header");
  if (datagram[0] != kCannelloniVersion) return reject("version is not 2");
  if (datagram[1] != kCannelloniOpData) return reject("op code is not DATA (0)");
  const auto count = static_cast<std::uint16_t>(datagram[3] << 8 | datagram[4]);

  // Walk every entry before yielding any, so a malformed datagram delivers nothing.
  std::size_t at = kCannelloniHeaderBytes;
  int unsupported = 0;
  for (std::uint16_t i = 0; i < count; ++i) {
    if (datagram.size() - at < kCannelloniEntryHeaderBytes) return reject("truncated entry header");
    const std::uint32_t can_id = ReadBe32(&datagram[at]);
    const std::uint8_t len_byte = datagram[at + 4];
    at += kCannelloniEntryHeaderBytes;
    const bool fd = (len_byte & kCannelloniFdFlag) != 0;
    const std::uint8_t len = len_byte & static_cast<std::uint8_t>(~kCannelloniFdFlag);
    if (fd) {
      if (len > kFdMaxLen) return reject("CAN FD length above 64");
      if (datagram.size() - at < 1) return reject("truncated CAN FD flags");
      at += 1;
    } else if (len > kClassicMaxLen) {
      return reject("classic CAN length above 8");
    }
    const bool remote = (can_id & kCannelloniRtrFlag) != 0;
    if (!remote) {
      if (datagram.size() - at < len) return reject("truncated entry data");
      at += len;
    }
    if ((can_id & kCannelloniEffFlag) == 0 && (can_id & ~kFlagMask) > kStandardIdMask) {
      return reject("standard id wider than 11 bits");
    }
    if (fd || remote || (can_id & kCannelloniErrFlag) != 0) ++unsupported;
  }
  if (at != datagram.size()) return reject("bytes after the last entry");

  bytes_ = datagram;
  cursor_ = kCannelloniHeaderBytes;
  remaining_ = count;
  count_ = count;
  sequence_ = datagram[2];
  unsupported_ = unsupported;
  return true;
}

bool CannelloniReader::Next(Frame& frame) {
  // Parse() has validated every length, so no bounds are re-checked here.
  while (remaining_ > 0) {
    --remaining_;
    const std::uint32_t can_id = ReadBe32(&bytes_[cursor_]);
    const std::uint8_t len_byte = bytes_[cursor_ + 4];
    cursor_ += kCannelloniEntryHeaderBytes;
    const bool fd = (len_byte & kCannelloniFdFlag) != 0;
    const std::uint8_t len = len_byte & static_cast<std::uint8_t>(~kCannelloniFdFlag);
    if (fd) cursor_ += 1;
    const bool remote = (can_id & kCannelloniRtrFlag) != 0;
    const std::size_t data_at = cursor_;
    if (!remote) cursor_ += len;
    if (fd || remote || (can_id & kCannelloniErrFlag) != 0) continue;

    Frame f;
    f.extended = (can_id & kCannelloniEffFlag) != 0;
    f.id = can_id & (f.extended ? kExtendedIdMask : kStandardIdMask);
    f.dlc = len;
    std::memcpy(f.data.data(), &bytes_[data_at], len);
    frame = f;
    return true;
  }
  return false;
}

in_addr ParseLoopbackHost(const std::string& field, const std::string& host) {
  in_addr a{};
  const std::string& text = host == "localhost" ? std::string("127.0.0.1") : host;
  if (::inet_pton(AF_INET, text.c_str(), &a) != 1) {
    ThrowConfigError(field, host, "not an IPv4 address (only loopback 127.x.y.z is allowed)");
  }
  if (!IsLoopback(a)) {
    ThrowConfigError(field, host, "not a loopback address: the UDP bus never leaves this machine");
  }
  return a;
}

std::unique_ptr<UdpBusPort> UdpBusPort::Open(const UdpBusParams& params, std::string* error) {
  const in_addr host = ParseLoopbackHost("udp.host", params.host);
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    SetError(error, fmt::format("socket(AF_INET, SOCK_DGRAM): {}", std::strerror(errno)));
    return nullptr;
  }
  std::unique_ptr<UdpBusPort> port(new UdpBusPort(fd, host));

  sockaddr_in local{};
  local.sin_family = AF_INET;
  local.sin_addr = host;
  local.sin_port = htons(params.local_port);
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&local), sizeof local) < 0) {
    SetError(error,
             fmt::format("bind {}:{}: {}", params.host, params.local_port, std::strerror(errno)));
    return nullptr;
  }
  socklen_t len = sizeof local;
  if (::getsockname(fd, reinterpret_cast<sockaddr*>(&local), &len) < 0) {
    SetError(error, fmt::format("getsockname: {}", std::strerror(errno)));
    return nullptr;
  }
  port->local_port_ = ntohs(local.sin_port);
  // Peers are validated against the bound port, so a port-0 local bind is checked too.
  for (std::uint16_t peer : params.peer_ports) port->AddPeer(peer);
  return port;
}

UdpBusPort::~UdpBusPort() {
  if (fd_ >= 0) ::close(fd_);
}

void UdpBusPort::AddPeer(std::uint16_t port) {
  const std::string field = fmt::format("udp.peer_ports[{}]", peer_ports_.size());
  if (port == 0) ThrowConfigError(field, "0", "a peer needs a fixed port");
  if (port == local_port_) {
    ThrowConfigError(field, fmt::format("{}", port), "equals the local port");
  }
  if (std::find(peer_ports_.begin(), peer_ports_.end(), port) != peer_ports_.end()) {
    ThrowConfigError(field, fmt::format("{}", port), "listed twice");
  }
  Peer peer;
  peer.address.sin_family = AF_INET;
  peer.address.sin_addr = host_;
  peer.address.sin_port = htons(port);
  peers_.push_back(peer);
  peer_ports_.push_back(port);
}

std::string UdpBusPort::LocalAddress() const {
  sockaddr_in local{};
  socklen_t len = sizeof local;
  if (::getsockname(fd_, reinterpret_cast<sockaddr*>(&local), &len) < 0) return "";
  char text[INET_ADDRSTRLEN] = {};
  ::inet_ntop(AF_INET, &local.sin_addr, text, sizeof text);
  return text;
}

bool UdpBusPort::Send(const Frame& frame, TimeNs /*now*/) {
  const std::size_t size = EncodeCannelloni(std::span<const Frame>(&frame, 1), sequence_,
                                            std::span<std::uint8_t>(tx_buffer_));
  if (size == 0) {
    ++stats_.tx_invalid;
    return false;
  }
  ++sequence_;
  bool all_queued = true;
  for (const Peer& peer : peers_) {
    const ssize_t n =
        ::sendto(fd_, tx_buffer_.data(), size, MSG_DONTWAIT,
                 reinterpret_cast<const sockaddr*>(&peer.address), sizeof peer.address);
    if (n == static_cast<ssize_t>(size)) {
      ++stats_.datagrams_sent;
      continue;
    }
    all_queued = false;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == ENOBUFS)) {
      ++stats_.send_would_block;
    } else {
      ++stats_.send_errors;
    }
    stats_.last_errno = n < 0 ? errno : EIO;
  }
  if (all_queued) ++stats_.frames_sent;
  return all_queued;
}

void UdpBusPort::CheckSequence(const sockaddr_in& source, std::uint8_t sequence) {
  for (Peer& peer : peers_) {
    if (peer.address.sin_port != source.sin_port ||
        peer.address.sin_addr.s_addr != source.sin_addr.s_addr) {
      continue;
    }
    if (peer.seen && sequence != static_cast<std::uint8_t>(peer.last_sequence + 1)) {
      ++stats_.sequence_gaps;
    }
    peer.seen = true;
    peer.last_sequence = sequence;
    return;
  }
}

bool UdpBusPort::ReadDatagram(TimeNs& read_time) {
  sockaddr_in source{};
  socklen_t source_len = sizeof source;
  const ssize_t n = ::recvfrom(fd_, rx_buffer_.data(), rx_buffer_.size(), MSG_DONTWAIT | MSG_TRUNC,
                               reinterpret_cast<sockaddr*>(&source), &source_len);
  if (n < 0) {
    // ECONNREFUSED can surface from an earlier ICMP; it says nothing about this datagram.
    if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR && errno != ECONNREFUSED) {
      ++stats_.rx_errors;
      stats_.last_errno = errno;
    }
    reading_ = false;
    return false;
  }
  read_time = MonotonicNowNs();
  ++stats_.datagrams_received;
  if (source.sin_family != AF_INET || !IsLoopback(source.sin_addr)) {
    ++stats_.foreign_datagrams;
    reading_ = false;
    return true;
  }
  // Only a configured peer (address and port) is on the bus; any other local process that
  // finds the port is dropped before its bytes are looked at.
  if (!IsPeer(source)) {
    ++stats_.unknown_source_datagrams;
    stats_.last_unknown_source_port = ntohs(source.sin_port);
    reading_ = false;
    return true;
  }
  if (static_cast<std::size_t>(n) > rx_buffer_.size()) {
    ++stats_.malformed_datagrams;
    stats_.last_malformed_reason = "datagram larger than the receive buffer";
    reading_ = false;
    return true;
  }
  if (!reader_.Parse(
          std::span<const std::uint8_t>(rx_buffer_.data(), static_cast<std::size_t>(n)))) {
    ++stats_.malformed_datagrams;
    stats_.last_malformed_reason = reader_.reason();
    reading_ = false;
    return true;
  }
  stats_.unsupported_frames += static_cast<std::uint64_t>(reader_.unsupported());
  CheckSequence(source, reader_.sequence());
  reading_ = true;
  return true;
}

bool UdpBusPort::IsPeer(const sockaddr_in& source) const {
  for (const Peer& peer : peers_) {
    if (peer.address.sin_port == source.sin_port &&
        peer.address.sin_addr.s_addr == source.sin_addr.s_addr) {
      return true;
    }
  }
  return false;
}

bool UdpBusPort::Receive(Frame& frame, TimeNs& timestamp) {
  for (int datagrams = 0;;) {
    if (reading_) {
      if (reader_.Next(frame)) {
        timestamp = datagram_time_;
        ++stats_.frames_received;
        return true;
      }
      reading_ = false;
    }
    if (datagrams == kMaxDatagramsPerReceive) return false;
    ++datagrams;
    if (!ReadDatagram(datagram_time_)) return false;
  }
}

std::string ReceiveCountersText(const CanPort& port) {
  const auto* udp = dynamic_cast<const UdpBusPort*>(&port);
  if (udp == nullptr) return "";
  const UdpBusStats& s = udp->Stats();
  return fmt::format("rx-rejected {} (not a peer) rx-malformed {}",
                     s.unknown_source_datagrams + s.foreign_datagrams, s.malformed_datagrams);
}

}  // namespace ehsteer::can
