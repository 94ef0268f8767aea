// Range checks of the NMEA 2000 GNSS decoders (issue 10): a value outside the field's physical
// domain is a broken receiver; the decoder rejects it instead of decoding or wrapping it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

#include "can/messages.h"
#include "common/units.h"

namespace ehsteer::can {
namespace {

constexpr std::uint8_t kGnssSa = 0x1D;

void PutI32(Frame& f, int index, std::int32_t v) {
  for (int i = 0; i < 4; ++i) f.data[index + i] = static_cast<std::uint8_t>(static_cast<std::uint32_t>(v) >> (8 * i));
}

void PutI16(Frame& f, int index, std::int32_t v) {
  f.data[index] = static_cast<std::uint8_t>(v & 0xFF);
  f.data[index + 1] = static_cast<std::uint8_t>((v >> 8) & 0xFF);
}

TEST(GnssRange, ALatitudeBeyondThePolesIsRejected) {
  Frame f = Encode(GnssPositionRapidUpdate{45.0, 10.0}, kGnssSa);
  PutI32(f, 0, -1'490'000'000);  // -149 deg
  const auto d = DecodeGnssPositionRapidUpdate(f);
  EXPECT_FALSE(d.ok);
  EXPECT_STREQ(d.reason, "latitude outside -90..90 deg");
  PutI32(f, 0, 900'000'000);  // exactly the pole: valid
  EXPECT_TRUE(DecodeGnssPositionRapidUpdate(f).ok);
  PutI32(f, 0, 900'000'001);
  EXPECT_FALSE(DecodeGnssPositionRapidUpdate(f).ok);
}

TEST(GnssRange, ALongitudeBeyond180DegIsRejectedButNotAvailableStaysEmpty) {
  Frame f = Encode(GnssPositionRapidUpdate{45.0, 10.0}, kGnssSa);
  PutI32(f, 4, 1'800'000'001);
  EXPECT_FALSE(DecodeGnssPositionRapidUpdate(f).ok);
  PutI32(f, 4, 0x7FFFFFFF);  // not available
  const auto d = DecodeGnssPositionRapidUpdate(f);
  ASSERT_TRUE(d.ok);
  EXPECT_FALSE(d.value.longitude_deg.has_value());
}

TEST(GnssRange, AHeadingOfAFullTurnOrMoreIsRejectedNotWrapped) {
  VesselHeading m;
  m.yaw_rad = 0.3;
  Frame f = Encode(m, kGnssSa);
  PutI16(f, 1, 62831);  // 6.2831 rad < 2 pi: valid
  EXPECT_TRUE(DecodeVesselHeading(f).ok);
  for (const std::int32_t raw : {62832, 65520, 0xFFFC}) {
    PutI16(f, 1, raw);
    const auto d = DecodeVesselHeading(f);
    EXPECT_FALSE(d.ok) << raw;
    EXPECT_STREQ(d.reason, "heading outside 0..2 pi") << raw;
  }
  PutI16(f, 1, 0xFFFF);  // not available
  EXPECT_TRUE(DecodeVesselHeading(f).ok);
}

TEST(GnssRange, AnAttitudeAngleBeyondPiIsRejectedNotWrapped) {
  Attitude m;
  m.yaw_rad = 0.1;
  m.pitch_rad = 0.0;
  m.roll_rad = 0.0;
  Frame f = Encode(m, kGnssSa);
  ASSERT_TRUE(DecodeAttitude(f).ok);
  PutI16(f, 1, -31417);  // yaw < -pi
  const auto d = DecodeAttitude(f);
  EXPECT_FALSE(d.ok);
  EXPECT_STREQ(d.reason, "yaw, pitch or roll outside -pi..pi");
  PutI16(f, 1, -31416);  // -pi rounded: valid
  EXPECT_TRUE(DecodeAttitude(f).ok);
  PutI16(f, 5, 31417);  // roll > pi
  EXPECT_FALSE(DecodeAttitude(f).ok);
}

TEST(GnssRange, EveryEncodedYawStillDecodes) {
  for (double yaw = -kPi; yaw <= kPi; yaw += 0.01) {
    VesselHeading h;
    h.yaw_rad = yaw;
    EXPECT_TRUE(DecodeVesselHeading(Encode(h, kGnssSa)).ok) << yaw;
    Attitude a;
    a.yaw_rad = yaw;
    a.pitch_rad = yaw / 2;
    a.roll_rad = -yaw;
    EXPECT_TRUE(DecodeAttitude(Encode(a, kGnssSa)).ok) << yaw;
  }
}

}  // namespace
}  // namespace ehsteer::can
