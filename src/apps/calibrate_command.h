// `ehsteer calibrate`: the thesis's identification (2.4) run by the Calibrator node
// (experiments/calibrate.h) through the steering ECU's valve side, on the twin or on a machine.
//   ehsteer calibrate SCENARIO [--out DIR] [--set key=value]... [--check FILE] [options]
//       the twin of SCENARIO in process (virtual buses, the same node and frames); then, unless
//       --no-check, the check scenario (default SCENARIO) is run with the scenario's hand-set
//       controller and with the calibrated one, and both RMS angle errors are printed.
//   ehsteer calibrate --can1 SPEC --can2 SPEC [--config FILE] [--yes] [--out DIR] [options]
//       a machine (SocketCAN) or `ehsteer plant` (UDP bus) in real time, 1 ms loop; asks the
//       operator to confirm before the first motion (--yes skips it), blocks the valve at the end,
//       on every abort and on SIGINT / SIGTERM.
// Options: --centre DEG --limit DEG --start DEG --window DEG --setpoints LIST --wheel-timeout S
//          --manual-input DEG --no-dead-time. Output: DIR/calibration.toml (the controller config
//          `ehsteer ecu --config` takes as it is), calibration.md, .json, .csv and SVG plots.
// Exit codes: 0 calibrated, 1 aborted (the reason is printed; the valve was blocked), 2 bad input.
#pragma once

#include <memory>
#include <ostream>

namespace CLI {
class App;
}

namespace ehsteer::apps {

class CalibrateCommand {
 public:
  explicit CalibrateCommand(CLI::App& app);
  ~CalibrateCommand();
  bool Selected() const;
  int Run(std::ostream& out);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ehsteer::apps
