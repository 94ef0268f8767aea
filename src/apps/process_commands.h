// `ehsteer ecu` and `ehsteer plant`: the steering ECU and the twin as real-time processes on
// real transports (UDP bus on loopback, SocketCAN), with the same node code as the in-process
// simulation.
//   ehsteer ecu   --config FILE --can1 SPEC --can2 SPEC [--duration S] [--sched-fifo] [--log FILE]
//                 (controller.tau_dt_s must be in FILE or --set when dead-time compensation is on)
//   ehsteer plant --config FILE --can1 SPEC --can2 SPEC [--duration S] [--sched-fifo] [--out DIR]
//                 [--no-tracker]
//   ehsteer tracker --config FILE --can1 SPEC [--duration S] [--sched-fifo] [--log FILE]
// `tracker` is the path tracker of a field scenario (`[path]`, `[tracker]`, `[tractor]` antenna
// and wheelbase, `[field]` origin): it reads the GNSS/INS receiver's NMEA 2000 frames on channel
// 1 - a real receiver on a tractor, or `ehsteer plant --no-tracker` - and sends Target Angle or
// Guidance System Command to the steering ECU.
// Both run a 1 ms loop on CLOCK_MONOTONIC with absolute deadlines, print a one-line status every
// second, report the histogram of wake-up lateness at the end, and stop cleanly on SIGINT /
// SIGTERM (logs flushed, partial results written).
#pragma once

#include <ostream>
#include <string>
#include <vector>

namespace ehsteer::apps {

struct ProcessOptions {
  std::string config;
  std::vector<std::string> sets;  ///< --set key=value, applied after the file
  std::string can1;
  std::string can2;
  double duration_s = 0.0;  ///< 0: until SIGINT
  bool sched_fifo = false;
  std::string log_path;     ///< ecu: CSV log
  std::string out_dir = "out";  ///< plant: CSV + metrics JSON
  bool json = false;
  bool no_tracker = false;  ///< plant: a separate `ehsteer tracker` steers the field run
  std::string fault;        ///< plant: a fault case of the twin's own nodes (`ehsteer faults --list`)
  double fault_at_s = 3.0;  ///< plant: its onset [s of plant time]
};

int RunEcuProcess(const ProcessOptions& options, std::ostream& out);
int RunPlantProcess(const ProcessOptions& options, std::ostream& out);
int RunTrackerProcess(const ProcessOptions& options, std::ostream& out);

}  // namespace ehsteer::apps
