// pcap capture files of CAN frames, link type LINKTYPE_CAN_SOCKETCAN (227), readable by
// Wireshark/tshark, so identifiers can be checked by a decoder nobody here wrote.
//
// File = 24-byte global header, then per frame a 16-byte record header and a 16-byte SocketCAN
// frame. Header fields are written little-endian with the microsecond magic 0xA1B2C3D4, so the
// bytes are the same on every host (readers detect the order from the magic):
//   global: magic, version 2.4, thiszone 0, sigfigs 0, snaplen 65535, network 227
//   record: ts_sec, ts_usec (TimeNs truncated to the microsecond), incl_len 16, orig_len 16
//   frame:  can_id big-endian (| 0x80000000 for a 29-bit id), length, 3 zero bytes, 8 data
//           bytes (bytes past the length are written as 0, as the kernel zeroes them)
// pcap has no channel field: write one file per bus channel.
#pragma once

#include <array>
#include <cstdint>
#include <cstdio>
#include <string>

#include "can/frame.h"
#include "can/frame_sink.h"
#include "can/time_order.h"
#include "common/time.h"

namespace ehsteer::can {

inline constexpr std::uint32_t kLinkTypeCanSocketCan = 227;
inline constexpr std::uint32_t kSocketCanExtendedFlag = 0x80000000;
inline constexpr std::size_t kPcapGlobalHeaderBytes = 24;
inline constexpr std::size_t kPcapRecordBytes = 16 + 16;

std::array<std::uint8_t, kPcapGlobalHeaderBytes> PcapGlobalHeader();
/// Record header plus SocketCAN frame. Needs timestamp >= 0.
std::array<std::uint8_t, kPcapRecordBytes> PcapRecord(TimeNs timestamp, const Frame& frame);

/// Writes the global header on construction and a record per frame; a FrameSink too (the
/// channel is ignored). As a sink it merges the channels in time order (TimeOrderBuffer, 20 ms of
/// bus time held, the rest written by Flush) and writes epoch_ns + the bus time (wall-clock
/// times, as a capture has). Write() writes at once, as given. Write errors never throw on the
/// frame path; they show in Ok().
class PcapWriter : public FrameSink {
 public:
  /// Throws ConfigError if the file cannot be created.
  explicit PcapWriter(const std::string& path, TimeNs epoch_ns = 0);
  ~PcapWriter() override;
  PcapWriter(const PcapWriter&) = delete;
  PcapWriter& operator=(const PcapWriter&) = delete;

  void Write(TimeNs timestamp, const Frame& frame);
  void OnFrame(const Frame& frame, TimeNs timestamp, int channel) override;
  /// Writes the frames still held, then flushes the file.
  void Flush();
  bool Ok() const { return ok_; }
  std::uint64_t ReorderMoved() const { return order_.moved(); }

 private:
  std::FILE* file_ = nullptr;
  TimeNs epoch_ns_ = 0;
  TimeOrderBuffer order_;
  bool ok_ = true;
};

}  // namespace ehsteer::can
