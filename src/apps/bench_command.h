// `ehsteer bench`: the performance figures of issue 2 measured in-process.
//   realtime_factor    simulated seconds per wall second of the closed HIL sine loop
//                      (plant + two virtual buses + target, ECU, PVED-CC nodes), one core
//   controller_step_ns wall time of one SteeringController::Step, averaged over many calls
//   codec_messages_per_s      encode + decode round trips per second (Target Angle, wheel
//                             angle, Auxiliary Valve Command)
//   virtual_bus_frames_per_s  frames per wall second through the virtual bus, port to port
//   field_realtime_factor     the same for a path-tracking field run (issue 4): tractor,
//                             GNSS/INS node, chained-form tracker, EHPV, field load, on the
//                             Test 1 pattern sized to field_s simulated seconds at 2 km/h
//   field_hour_wall_s         wall seconds one simulated hour of that field work takes
#pragma once

#include <nlohmann/json.hpp>

namespace ehsteer::apps {

/// field_s <= 0 skips the field run.
nlohmann::json RunBenchmarks(double simulated_s, double field_s = 3600.0);

}  // namespace ehsteer::apps
