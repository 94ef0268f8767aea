// Shared by the libFuzzer harnesses: a property check that stops the run with a message (a
// finding), a CAN frame drawn from fuzz input that is likely to reach a decoder, and the entry
// point of a one-frame-per-input harness.
#pragma once

#include <fuzzer/FuzzedDataProvider.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "can/frame.h"
#include "can/j1939.h"
#include "can/messages.h"

namespace ehsteer::fuzz {

/// A violated property: print it and abort, which libFuzzer reports as a crash with the input.
[[noreturn]] inline void Fail(const std::string& what) {
  std::fprintf(stderr, "FUZZ PROPERTY VIOLATED: %s\n", what.c_str());
  std::fflush(stderr);
  std::abort();
}

#define EHSTEER_FUZZ_CHECK(cond, what) ((cond) ? static_cast<void>(0) : ::ehsteer::fuzz::Fail(what))

/// The libFuzzer entry point of a harness that checks one frame per input: `check` (a function
/// of `const can::Frame&`) on the frame ConsumeFrame draws from the input.
#define EHSTEER_FUZZ_ONE_FRAME_PER_INPUT(check)                                        \
  extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {  \
    FuzzedDataProvider in(data, size);                                                 \
    check(::ehsteer::fuzz::ConsumeFrame(in));                                          \
    return 0;                                                                          \
  }

/// A frame whose identifier is, most of the time, one of the database's messages (kMessageSpecs)
/// with drawn priority, source, destination and valve number; otherwise any 32-bit value. The
/// 11/29-bit flag is sometimes wrong, the DLC goes up to 15, the data bytes are free.
inline can::Frame ConsumeFrame(FuzzedDataProvider& in) {
  can::Frame f;
  const std::uint8_t how = in.ConsumeIntegral<std::uint8_t>();
  if (how < 200) {
    const can::MessageSpec& spec = can::kMessageSpecs[how % can::kMessageSpecs.size()];
    f.extended = spec.extended;
    if (spec.extended) {
      std::uint32_t pgn = spec.id_or_pgn;
      if (pgn == can::kAuxValveCommandPgnBase || pgn == can::kAuxValveEstimatedFlowPgnBase) {
        pgn += in.ConsumeIntegralInRange<std::uint32_t>(0, 17);  // 16, 17: past the last valve
      }
      can::J1939Id id;
      id.priority = in.ConsumeIntegralInRange<std::uint8_t>(0, can::kMaxPriority);
      id.edp = ((pgn >> 17) & 1) != 0;
      id.dp = ((pgn >> 16) & 1) != 0;
      id.pf = static_cast<std::uint8_t>(pgn >> 8);
      id.ps = can::IsPdu1Pgn(pgn) ? in.ConsumeIntegral<std::uint8_t>()
                                  : static_cast<std::uint8_t>(pgn);
      id.sa = in.ConsumeIntegral<std::uint8_t>();
      f.id = can::ComposeId(id);
    } else {
      f.id = spec.id_or_pgn;
    }
    if (how >= 190) f.extended = !f.extended;
  } else {
    f.id = in.ConsumeIntegral<std::uint32_t>();
    f.extended = in.ConsumeBool();
  }
  f.dlc = in.ConsumeIntegralInRange<std::uint8_t>(0, 15);
  for (std::uint8_t& b : f.data) b = in.ConsumeIntegral<std::uint8_t>();
  return f;
}

}  // namespace ehsteer::fuzz
