// Reading pcap capture files of CAN frames (the writer is can/pcap_writer.h), for `ehsteer can
// decode|replay` and the fuzz harness (fuzz/pcap_reader_fuzz.cc).
//
// Accepted: the classic pcap format in either byte order, with the microsecond (0xA1B2C3D4) or
// nanosecond (0xA1B23C4D) magic, link type LINKTYPE_CAN_SOCKETCAN (227; the top 4 bits of the
// link-type field carry FCS information and are ignored). Every record is a SocketCAN frame:
//   can_id big-endian with the <linux/can.h> flags | len | 3 bytes padding/flags | data(len)
// A 29-bit id has 0x80000000 set; bytes of the record past 8 + len are ignored.
// Rejected, as a ConfigError "<name>: why" or "<name>: record <n>: why" (n from 1): a truncated
// global header, record header or record, another link type, a record shorter than its
// SocketCAN header or its length, error and remote frames, len > 8 (CAN FD), an 11-bit id above
// 0x7FF and a timestamp fraction of a second or more.
// Records come back in file order as CandumpRecord with interface "pcap" (pcap has no channel)
// and the timestamp in ns since the epoch of the file.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "can/candump_log.h"

namespace ehsteer::can {

inline constexpr std::uint32_t kPcapMagicUs = 0xA1B2C3D4;
inline constexpr std::uint32_t kPcapMagicNs = 0xA1B23C4D;
inline constexpr std::uint32_t kPcapngMagic = 0x0A0D0D0A;  ///< pcapng: recognised, not read
inline constexpr std::string_view kPcapInterface = "pcap";

/// True for the pcap magics of either byte order and resolution, `magic` being the first four
/// bytes of the file read little-endian.
bool IsPcapMagic(std::uint32_t magic);

/// Parses a whole capture held in memory; `name` names it in error messages. Throws ConfigError.
std::vector<CandumpRecord> ParsePcap(std::span<const std::uint8_t> bytes, const std::string& name);

/// Reads `path` and parses it; ConfigError naming the path when it cannot be opened.
std::vector<CandumpRecord> ReadPcapFile(const std::string& path);

}  // namespace ehsteer::can
