#include "can/pcap_writer.h"

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "can/j1939.h"
#include "common/error.h"

namespace ehsteer::can {
namespace {

constexpr std::uint32_t kPcapMagicMicroseconds = 0xA1B2C3D4;
constexpr std::uint32_t kSnapLength = 65535;
constexpr std::uint32_t kSocketCanFrameBytes = 16;

void PutLe32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
void PutLe16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
void PutBe32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (24 - 8 * i));
}

}  // namespace

std::array<std::uint8_t, kPcapGlobalHeaderBytes> PcapGlobalHeader() {
  std::array<std::uint8_t, kPcapGlobalHeaderBytes> h{};
  PutLe32(&h[0], kPcapMagicMicroseconds);
  PutLe16(&h[4], 2);   // version major
  PutLe16(&h[6], 4);   // version minor
  PutLe32(&h[8], 0);   // thiszone: timestamps are UTC
  PutLe32(&h[12], 0);  // sigfigs
  PutLe32(&h[16], kSnapLength);
  PutLe32(&h[20], kLinkTypeCanSocketCan);
  return h;
}

std::array<std::uint8_t, kPcapRecordBytes> PcapRecord(TimeNs timestamp, const Frame& frame) {
  EHSTEER_CHECK(timestamp >= 0);
  std::array<std::uint8_t, kPcapRecordBytes> r{};
  PutLe32(&r[0], static_cast<std::uint32_t>(timestamp / kNsPerS));
  PutLe32(&r[4], static_cast<std::uint32_t>((timestamp % kNsPerS) / kNsPerUs));
  PutLe32(&r[8], kSocketCanFrameBytes);
  PutLe32(&r[12], kSocketCanFrameBytes);
  const std::uint32_t can_id = frame.extended
                                   ? (frame.id & kExtendedIdMask) | kSocketCanExtendedFlag
                                   : frame.id & kStandardIdMask;
  PutBe32(&r[16], can_id);
  const std::uint8_t len = std::min<std::uint8_t>(frame.dlc, 8);
  r[20] = len;
  for (std::uint8_t i = 0; i < len; ++i) r[24 + i] = frame.data[i];
  return r;
}

PcapWriter::PcapWriter(const std::string& path, TimeNs epoch_ns) : epoch_ns_(epoch_ns) {
  if (epoch_ns < 0) ThrowConfigError("pcap epoch_ns", std::to_string(epoch_ns), "must be >= 0");
  file_ = std::fopen(path.c_str(), "wb");
  if (file_ == nullptr) ThrowConfigError("pcap path", path, std::strerror(errno));
  const auto header = PcapGlobalHeader();
  if (std::fwrite(header.data(), 1, header.size(), file_) != header.size()) ok_ = false;
}

PcapWriter::~PcapWriter() {
  if (file_ != nullptr) {
    order_.Drain([this](const TimeOrderBuffer::Entry& e) { Write(epoch_ns_ + e.timestamp, e.frame); });
    std::fclose(file_);
  }
}

void PcapWriter::Write(TimeNs timestamp, const Frame& frame) {
  const auto record = PcapRecord(timestamp, frame);
  if (std::fwrite(record.data(), 1, record.size(), file_) != record.size()) ok_ = false;
}

void PcapWriter::OnFrame(const Frame& frame, TimeNs timestamp, int channel) {
  order_.Push(frame, timestamp, channel,
              [this](const TimeOrderBuffer::Entry& e) { Write(epoch_ns_ + e.timestamp, e.frame); });
}

void PcapWriter::Flush() {
  order_.Drain([this](const TimeOrderBuffer::Entry& e) { Write(epoch_ns_ + e.timestamp, e.frame); });
  if (std::fflush(file_) != 0) ok_ = false;
}

}  // namespace ehsteer::can
