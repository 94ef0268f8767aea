// The cannelloni datagram reader of the UDP bus (can/udp_bus.h) on arbitrary datagrams.
// Properties: no crash or undefined behaviour; a rejected datagram yields no frame and gives a
// reason; an accepted one yields exactly count() - unsupported() frames, each a valid classic
// frame (DLC <= 8, id within 11 or 29 bits); and when it has no CAN FD / remote / error entries,
// EncodeCannelloni of its frames with its sequence number gives back the same bytes.
#include <span>
#include <vector>

#include <fmt/format.h>

#include "can/j1939.h"
#include "can/udp_bus.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace ehsteer;
  const std::span<const std::uint8_t> datagram(data, size);
  can::CannelloniReader reader;
  can::Frame f;
  if (!reader.Parse(datagram)) {
    EHSTEER_FUZZ_CHECK(reader.reason()[0] != '\0', "datagram rejected without a reason");
    EHSTEER_FUZZ_CHECK(!reader.Next(f), "a rejected datagram yields a frame");
    return 0;
  }
  std::vector<can::Frame> frames;
  while (reader.Next(f)) {
    EHSTEER_FUZZ_CHECK(f.dlc <= 8, fmt::format("frame with DLC {}", f.dlc));
    EHSTEER_FUZZ_CHECK(f.id <= (f.extended ? can::kExtendedIdMask : can::kStandardIdMask),
                       fmt::format("frame id 0x{:X} too wide", f.id));
    frames.push_back(f);
  }
  EHSTEER_FUZZ_CHECK(static_cast<int>(frames.size()) + reader.unsupported() == reader.count(),
                     fmt::format("{} frames + {} unsupported of {} entries", frames.size(),
                                 reader.unsupported(), reader.count()));
  if (reader.unsupported() == 0) {
    std::vector<std::uint8_t> out(size + 16);
    const std::size_t n = can::EncodeCannelloni(frames, reader.sequence(), out);
    EHSTEER_FUZZ_CHECK(n == size && std::equal(out.begin(), out.begin() + static_cast<long>(n), data),
                       fmt::format("re-encoded datagram differs ({} bytes from {})", n, size));
  }
  return 0;
}
