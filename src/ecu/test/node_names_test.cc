// The NAMEs our nodes claim with (ISO 11783-5): reserved bit 48 is 0, the manufacturer code is
// one that NMEA 2000 / ISOBUS tools read as a code (not 2045-2047, "not available"), and every
// NAME is unique on the network.
#include <gtest/gtest.h>

#include <set>
#include <vector>

#include "can/messages.h"
#include "ecu/gnss_node.h"
#include "ecu/path_tracker_node.h"
#include "ecu/pved_node.h"
#include "ecu/steering_ecu.h"

namespace ehsteer::ecu {
namespace {

std::vector<can::Name> DefaultNames() {
  return {SteeringEcuConfig{}.name, PvedNodeConfig{}.name, GnssNodeConfig{}.name,
          PathTrackerConfig{}.name};
}

TEST(NodeNames, EveryDefaultNameSendsReservedBit48AsZero) {
  for (const can::Name& n : DefaultNames()) {
    EXPECT_EQ(can::EncodeName(n) >> 48 & 1, 0u) << std::hex << can::EncodeName(n);
    EXPECT_NO_THROW(can::ValidateName(n));
  }
}

TEST(NodeNames, EveryDefaultNameCarriesAManufacturerCodeToolsReadAsACode) {
  for (const can::Name& n : DefaultNames()) {
    EXPECT_LT(n.manufacturer_code, 2045) << "2045-2047 read as not available";
    EXPECT_EQ(n.manufacturer_code, can::kEhsteerManufacturerCode);
  }
}

TEST(NodeNames, EveryDefaultNameIsUnique) {
  std::set<std::uint64_t> seen;
  for (const can::Name& n : DefaultNames()) EXPECT_TRUE(seen.insert(can::EncodeName(n)).second);
}

}  // namespace
}  // namespace ehsteer::ecu
