// The fault matrix (`ehsteer faults`, docs/faults.md): every fault the steering network must
// survive, injected into the twin in-process on the virtual buses, with the reaction observed.
//
// Each case runs the rig (target source or path tracker, steering ECU, PVED-CC, plant) from
// t = 0 with auto-steer engaged and the wheel moving (sine 5 deg at 0.5 Hz, at its zero
// crossing at the onset, 1.5 s), injects one fault at the onset and watches the valve input of
// the plant (the PVED-CC's block / spool command, every millisecond) for 0.6 s:
//   time to block = the instant from which the valve stays blocked to the end of the window,
//                   minus the reference: the delivery of the last good frame of the stream the
//                   fault cuts (before the onset), or the onset itself when nothing is cut
//                   (an address claim, a bad value: the first bad frame comes at the onset)
// Block cases pass when the valve is blocked within kBlockDeadlineNs and the reaction (ECU
// state and fault, PVED-CC timeout, tracker fault) is the expected one. Rejection cases
// (commands from senders that hold no claim) pass when the frames are counted as rejected and
// steering goes on undisturbed. The recovery case passes when a latched fault holds while the
// source keeps sending "on" and clears with the operator's off -> on.
#pragma once

#include <ostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/time.h"
#include "sim/fault_injection.h"

namespace ehsteer::experiments {

inline constexpr TimeNs kBlockDeadlineNs = 300 * kNsPerMs;

struct FaultRow {
  std::string id;        ///< short name (`ehsteer faults --case ID`)
  std::string fault;     ///< what was injected
  std::string expected;  ///< the reaction the design promises
  std::string observed;  ///< what the nodes did
  std::string reason;    ///< the reason the system gives (ECU / tracker / actuator)
  double time_to_block_ms = 0.0;  ///< NaN: not blocked (or not a block case)
  bool block_case = true;
  bool pass = false;
};

struct FaultMatrix {
  std::vector<FaultRow> rows;
  int passed() const;
};

/// The scenario TOML the cases run on: "sine" (the HIL sine, every case but the GNSS ones) or
/// "field" (path Test 2 at 5.5 km/h); `ehsteer faults --rig NAME`, so that the process tests run
/// the same rig. Throws ConfigError naming another name.
std::string FaultRigScenario(const std::string& rig);
std::vector<std::string> FaultCaseIds();
/// Runs one case in-process; throws ConfigError naming an unknown id.
FaultRow RunFaultCase(const std::string& id);
FaultMatrix RunFaultMatrix();

/// For `ehsteer plant --fault ID --fault-at S` (tools/faults-udp.sh): the case's faults on the
/// twin's own nodes (target source, wheel-angle sensor), moved to `onset`. Throws ConfigError
/// for a case that needs nodes of the other process or a rogue node.
std::vector<std::pair<sim::NodeRole, sim::PortFaultSpec>> PlantSideFaults(const std::string& id, TimeNs onset);

nlohmann::json ToJson(const FaultMatrix& matrix);
void PrintFaultMatrix(const FaultMatrix& matrix, std::ostream& out);

}  // namespace ehsteer::experiments
