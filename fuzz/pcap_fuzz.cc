// The pcap reader (can/pcap_reader.h) on arbitrary captures.
// Properties: no crash, hang or undefined behaviour; bad input is a ConfigError naming the
// capture, nothing else escapes; every record is a valid classic frame; the records written
// again with the pcap writer (can/pcap_writer.h) read back as the same frames, timestamps
// truncated to the microsecond (the writer's resolution).
#include <string>
#include <vector>

#include <fmt/format.h>

#include "can/j1939.h"
#include "can/pcap_reader.h"
#include "can/pcap_writer.h"
#include "common/error.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace ehsteer;
  std::vector<can::CandumpRecord> records;
  try {
    records = can::ParsePcap({data, size}, "fuzz.pcap");
  } catch (const ConfigError& e) {
    EHSTEER_FUZZ_CHECK(std::string(e.what()).rfind("fuzz.pcap: ", 0) == 0,
                       std::string("error does not name the capture: ") + e.what());
    return 0;
  }
  const auto header = can::PcapGlobalHeader();
  std::vector<std::uint8_t> again(header.begin(), header.end());
  for (const can::CandumpRecord& r : records) {
    EHSTEER_FUZZ_CHECK(r.timestamp >= 0, "negative timestamp");
    EHSTEER_FUZZ_CHECK(r.frame.dlc <= 8, fmt::format("DLC {}", r.frame.dlc));
    EHSTEER_FUZZ_CHECK(
        r.frame.id <= (r.frame.extended ? can::kExtendedIdMask : can::kStandardIdMask),
        fmt::format("id 0x{:X} too wide", r.frame.id));
    const auto record = can::PcapRecord(r.timestamp, r.frame);
    again.insert(again.end(), record.begin(), record.end());
  }
  const std::vector<can::CandumpRecord> reread = can::ParsePcap(again, "again.pcap");
  EHSTEER_FUZZ_CHECK(reread.size() == records.size(), "re-written capture has another size");
  for (std::size_t i = 0; i < records.size(); ++i) {
    EHSTEER_FUZZ_CHECK(reread[i].frame == records[i].frame,
                       fmt::format("record {} reads back as another frame", i + 1));
    EHSTEER_FUZZ_CHECK(reread[i].timestamp == records[i].timestamp / kNsPerUs * kNsPerUs,
                       fmt::format("record {} reads back at another time", i + 1));
  }
  return 0;
}
