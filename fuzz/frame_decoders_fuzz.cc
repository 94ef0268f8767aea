// Every frame decoder of can/messages.h and the descriptions of can/decode.h on an arbitrary frame
// (one per input, fuzz_support.h ConsumeFrame).
// Properties: no crash or undefined behaviour; at most one decoder accepts a frame (identifiers
// are distinct); DecodeFrame calls a frame decoded exactly when a decoder accepts it, malformed
// only when it names a known message; a rejection always gives a reason; every decoded field
// prints a value and carries a finite number or none.
#include <cmath>
#include <string>

#include <fmt/format.h>

#include "can/decode.h"
#include "can/messages.h"
#include "fuzz_support.h"

namespace ehsteer::fuzz {
namespace {

template <typename Result>
int Accepted(const Result& r, const char* decoder) {
  if (!r.ok) {
    EHSTEER_FUZZ_CHECK(r.reason != nullptr && r.reason[0] != '\0',
                       fmt::format("{} rejected a frame without a reason", decoder));
  }
  return r.ok ? 1 : 0;
}

void FuzzOne(const can::Frame& f) {
  int accepted = 0;
  accepted += Accepted(can::DecodeGnssPositionRapidUpdate(f), "DecodeGnssPositionRapidUpdate");
  accepted += Accepted(can::DecodeSpeed(f), "DecodeSpeed");
  accepted += Accepted(can::DecodeVesselHeading(f), "DecodeVesselHeading");
  accepted += Accepted(can::DecodeAttitude(f), "DecodeAttitude");
  accepted += Accepted(can::DecodeTargetAngle(f), "DecodeTargetAngle");
  accepted += Accepted(can::DecodeSteeredWheelAngle(f), "DecodeSteeredWheelAngle");
  accepted += Accepted(can::DecodeGuidanceSystemCommand(f), "DecodeGuidanceSystemCommand");
  accepted += Accepted(can::DecodeGuidanceMachineStatus(f), "DecodeGuidanceMachineStatus");
  accepted += Accepted(can::DecodeAuxValveCommand(f), "DecodeAuxValveCommand");
  accepted += Accepted(can::DecodeAuxValveEstimatedFlow(f), "DecodeAuxValveEstimatedFlow");
  accepted += Accepted(can::DecodeAddressClaimed(f), "DecodeAddressClaimed");
  accepted += Accepted(can::DecodeRequest(f), "DecodeRequest");
  const auto id = [&f] {
    return fmt::format("id 0x{:08X} {} DLC {}", f.id, f.extended ? "29-bit" : "11-bit", f.dlc);
  };
  EHSTEER_FUZZ_CHECK(accepted <= 1, fmt::format("{}: {} decoders accept it", id(), accepted));

  const can::FrameDescription d = can::DecodeFrame(f);
  const std::string line = can::FormatDescription(d);
  EHSTEER_FUZZ_CHECK(!line.empty(), id() + ": empty description");
  EHSTEER_FUZZ_CHECK((d.kind == can::FrameKind::kDecoded) == (accepted == 1),
                     fmt::format("{}: DecodeFrame says '{}' but {} decoder(s) accept it", id(), line,
                                 accepted));
  if (d.kind == can::FrameKind::kMalformed) {
    EHSTEER_FUZZ_CHECK(d.name != "unknown" && !d.reason.empty(),
                       id() + ": malformed without a message name or reason: " + line);
  }
  for (const can::DecodedField& field : d.fields) {
    EHSTEER_FUZZ_CHECK(!field.value.empty(), id() + ": field '" + field.name + "' prints nothing");
    EHSTEER_FUZZ_CHECK(!field.number || std::isfinite(*field.number),
                       id() + ": field '" + field.name + "' has a non-finite number: " + line);
  }
}

}  // namespace
}  // namespace ehsteer::fuzz

EHSTEER_FUZZ_ONE_FRAME_PER_INPUT(ehsteer::fuzz::FuzzOne)
