// decode -> encode -> decode on every message of can/messages.h: a frame a decoder accepts,
// encoded again from the decoded value with the frame's own addressing, carries the same
// identifier and decodes to the same value (bit for bit: the scalings are exact on raw values).
// One frame per input (fuzz_support.h ConsumeFrame).
//
// Not checked here, because the decoders do not reject them yet (issue 10 section 2, owned by
// the faults work): GNSS values outside their documented range - latitude beyond +-90 deg,
// longitude beyond +-180 deg, a heading of 2 pi or more, an attitude yaw outside [-pi, pi] -
// which the encoder clamps or wraps. Once the decoders reject them, these frames never get here.
#include <cmath>
#include <string>

#include <fmt/format.h>

#include "can/messages.h"
#include "common/units.h"
#include "fuzz_support.h"

namespace ehsteer::fuzz {
namespace {

std::string Describe(const can::Frame& f) {
  std::string bytes;
  for (int i = 0; i < 8; ++i) bytes += fmt::format("{:02X}", f.data[static_cast<std::size_t>(i)]);
  return fmt::format("id 0x{:08X} {} DLC {} data {}", f.id, f.extended ? "29-bit" : "11-bit",
                     f.dlc, bytes);
}

/// `encode(value)` must give `f`'s identifier and decode back to `value`.
template <typename Decode, typename Encode>
void RoundTrip(const can::Frame& f, Decode decode, Encode encode, const char* message) {
  const auto first = decode(f);
  if (!first) return;
  const can::Frame again = encode(first.value);
  const auto second = decode(again);
  EHSTEER_FUZZ_CHECK(second.ok, fmt::format("{}: {} re-encoded as {} is rejected: {}", message,
                                            Describe(f), Describe(again), second.reason));
  EHSTEER_FUZZ_CHECK(again.id == f.id && again.extended == f.extended,
                     fmt::format("{}: {} re-encoded with another identifier: {}", message,
                                 Describe(f), Describe(again)));
  EHSTEER_FUZZ_CHECK(second.value == first.value,
                     fmt::format("{}: {} re-encoded as {} decodes to another value", message,
                                 Describe(f), Describe(again)));
}

bool InRange(const std::optional<double>& v, double lo, double hi) {
  return !v || (*v >= lo && *v <= hi);
}

void FuzzOne(const can::Frame& f) {
  const std::uint8_t sa = can::SourceOf(f.id);
  const std::uint8_t da = can::DestinationOf(f.id);
  const std::uint8_t prio = can::PriorityOf(f.id);

  if (const auto p = can::DecodeGnssPositionRapidUpdate(f);
      p && InRange(p.value.latitude_deg, -90.0, 90.0) &&
      InRange(p.value.longitude_deg, -180.0, 180.0)) {
    RoundTrip(f, can::DecodeGnssPositionRapidUpdate,
              [&](const auto& v) { return can::Encode(v, sa, prio); }, "GNSS Position");
  }
  RoundTrip(f, can::DecodeSpeed, [&](const auto& v) { return can::Encode(v, sa, prio); }, "Speed");
  // Heading raw (bytes 2-3) of 2 pi or more is wrapped by the decoder (see the header).
  if (static_cast<unsigned>(f.data[1] | f.data[2] << 8) < 62832u ||
      static_cast<unsigned>(f.data[1] | f.data[2] << 8) > 0xFFFCu) {
    RoundTrip(f, can::DecodeVesselHeading, [&](const auto& v) { return can::Encode(v, sa, prio); },
              "Vessel Heading");
  }
  const auto wire_yaw = static_cast<std::int16_t>(f.data[1] | f.data[2] << 8);
  if (std::fabs(wire_yaw * can::kAngleResolutionRad) <= kPi || wire_yaw > 0x7FFC) {
    RoundTrip(f, can::DecodeAttitude, [&](const auto& v) { return can::Encode(v, sa, prio); },
              "Attitude");
  }
  RoundTrip(f, can::DecodeTargetAngle, [](const auto& v) { return can::Encode(v); },
            "Target Angle");
  RoundTrip(f, can::DecodeSteeredWheelAngle, [](const auto& v) { return can::Encode(v); },
            "Steered Wheel Angle");
  RoundTrip(f, can::DecodeGuidanceSystemCommand,
            [&](const auto& v) { return can::Encode(v, sa, da, prio); }, "Guidance System Command");
  RoundTrip(f, can::DecodeGuidanceMachineStatus,
            [&](const auto& v) { return can::Encode(v, sa, da, prio); }, "Guidance Machine Status");
  RoundTrip(f, can::DecodeAuxValveCommand, [&](const auto& v) { return can::Encode(v, sa, prio); },
            "Auxiliary Valve Command");
  RoundTrip(f, can::DecodeAuxValveEstimatedFlow,
            [&](const auto& v) { return can::Encode(v, sa, prio); }, "Aux Valve Estimated Flow");
  RoundTrip(f, can::DecodeAddressClaimed,
            [&](const auto& v) { return can::Encode(v, sa, da, prio); }, "Address Claimed");
  RoundTrip(f, can::DecodeRequest, [&](const auto& v) { return can::Encode(v, sa, da, prio); },
            "Request");
}

}  // namespace
}  // namespace ehsteer::fuzz

EHSTEER_FUZZ_ONE_FRAME_PER_INPUT(ehsteer::fuzz::FuzzOne)
