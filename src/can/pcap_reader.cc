#include "can/pcap_reader.h"

#include <fmt/format.h>

#include <fstream>
#include <iterator>
#include <utility>

#include "can/j1939.h"
#include "can/pcap_writer.h"
#include "common/error.h"

namespace ehsteer::can {
namespace {

constexpr std::size_t kPcapRecordHeaderBytes = 16;
constexpr std::size_t kSocketCanHeaderBytes = 8;  ///< can_id, len, 3 bytes padding/flags
constexpr std::uint32_t kSocketCanRtrFlag = 0x40000000;
constexpr std::uint32_t kSocketCanErrFlag = 0x20000000;

std::uint32_t Le32(const std::uint8_t* p) {
  return std::uint32_t{p[0]} | std::uint32_t{p[1]} << 8 | std::uint32_t{p[2]} << 16 |
         std::uint32_t{p[3]} << 24;
}
std::uint32_t Be32(const std::uint8_t* p) {
  return std::uint32_t{p[3]} | std::uint32_t{p[2]} << 8 | std::uint32_t{p[1]} << 16 |
         std::uint32_t{p[0]} << 24;
}
std::uint32_t Swap32(std::uint32_t v) {
  return (v >> 24) | ((v >> 8) & 0xFF00) | ((v << 8) & 0xFF0000) | (v << 24);
}

[[noreturn]] void PcapError(const std::string& name, std::size_t record, const std::string& why) {
  if (record == 0) throw ConfigError(fmt::format("{}: {}", name, why));
  throw ConfigError(fmt::format("{}: record {}: {}", name, record, why));
}

}  // namespace

bool IsPcapMagic(std::uint32_t magic) {
  return magic == kPcapMagicUs || magic == kPcapMagicNs || magic == Swap32(kPcapMagicUs) ||
         magic == Swap32(kPcapMagicNs);
}

std::vector<CandumpRecord> ParsePcap(std::span<const std::uint8_t> bytes, const std::string& name) {
  if (bytes.size() < kPcapGlobalHeaderBytes) PcapError(name, 0, "truncated pcap header");
  const std::uint32_t magic = Le32(bytes.data());
  if (!IsPcapMagic(magic)) PcapError(name, 0, "not a pcap file (unknown magic number)");
  const bool swapped = magic == Swap32(kPcapMagicUs) || magic == Swap32(kPcapMagicNs);
  const auto u32 = [swapped](const std::uint8_t* p) { return swapped ? Be32(p) : Le32(p); };
  const bool nanoseconds = u32(bytes.data()) == kPcapMagicNs;
  const std::uint32_t link_type = u32(bytes.data() + 20) & 0x0FFFFFFF;  // top bits: FCS info
  if (link_type != kLinkTypeCanSocketCan) {
    PcapError(name, 0,
              fmt::format("link type {} is not LINKTYPE_CAN_SOCKETCAN ({})", link_type,
                          kLinkTypeCanSocketCan));
  }
  std::vector<CandumpRecord> records;
  std::size_t pos = kPcapGlobalHeaderBytes;
  std::size_t n = 0;
  while (pos < bytes.size()) {
    ++n;
    if (bytes.size() - pos < kPcapRecordHeaderBytes) PcapError(name, n, "truncated record header");
    const std::uint8_t* h = bytes.data() + pos;
    const std::uint32_t sec = u32(h);
    const std::uint32_t frac = u32(h + 4);
    const std::uint32_t incl = u32(h + 8);
    pos += kPcapRecordHeaderBytes;
    if (bytes.size() - pos < incl) PcapError(name, n, "truncated frame");
    if (incl < kSocketCanHeaderBytes) PcapError(name, n, "frame shorter than a SocketCAN header");
    const std::uint8_t* p = bytes.data() + pos;
    pos += incl;
    const std::uint32_t can_id = Be32(p);
    const std::uint8_t len = p[4];
    if (can_id & kSocketCanErrFlag) PcapError(name, n, "error frames are not supported");
    if (can_id & kSocketCanRtrFlag) PcapError(name, n, "remote frames are not supported");
    if (len > 8) PcapError(name, n, fmt::format("length {} (CAN FD is not supported)", len));
    if (incl < kSocketCanHeaderBytes + len) PcapError(name, n, "frame shorter than its length");
    if (frac >= (nanoseconds ? 1'000'000'000u : 1'000'000u)) {
      PcapError(name, n, "timestamp fraction out of range");
    }
    CandumpRecord r;
    r.timestamp = static_cast<TimeNs>(sec) * kNsPerS +
                  static_cast<TimeNs>(frac) * (nanoseconds ? 1 : kNsPerUs);
    r.interface = kPcapInterface;
    r.frame.extended = (can_id & kSocketCanExtendedFlag) != 0;
    r.frame.id = can_id & (r.frame.extended ? kExtendedIdMask : kStandardIdMask);
    if (!r.frame.extended && (can_id & 0x1FFFFFFF) > kStandardIdMask) {
      PcapError(name, n, "11-bit identifier above 0x7FF");
    }
    r.frame.dlc = len;
    for (std::uint8_t i = 0; i < len; ++i) r.frame.data[i] = p[kSocketCanHeaderBytes + i];
    records.push_back(std::move(r));
  }
  return records;
}

std::vector<CandumpRecord> ReadPcapFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) ThrowConfigError("capture file", path, "cannot be opened");
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                        std::istreambuf_iterator<char>());
  return ParsePcap(bytes, path);
}

}  // namespace ehsteer::can
