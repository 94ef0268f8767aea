// Google Benchmark micro-benchmarks of the real-time pieces (docs/benchmarks.md).
#include <cmath>

#include <benchmark/benchmark.h>

#include "control/steering_controller.h"
#include "guidance/chained_form.h"
#include "guidance/delay_compensated.h"
#include "guidance/path.h"
#include "plant/steering_plant.h"
#include "sim/hil_simulation.h"

namespace {

using namespace ehsteer;

void BM_SteeringControllerStep(benchmark::State& state) {
  control::SteeringController c{control::SteeringControllerParams{}};
  int i = 0;
  for (auto _ : state) {
    const double t = 5.0 * std::sin(++i * 1.5707963e-3);
    benchmark::DoNotOptimize(c.Step({t, t - 0.3, true}, 0.01));
  }
}
BENCHMARK(BM_SteeringControllerStep);

void BM_SteeringPlantStep(benchmark::State& state) {
  plant::SteeringPlant p{plant::SteeringPlantParams{}};
  plant::SteeringPlantInputs in;
  in.ehpv_block = false;
  TimeNs now = 0;
  int i = 0;
  for (auto _ : state) {
    in.ehpv_command = 0.3 * std::sin(++i * 1e-4);
    benchmark::DoNotOptimize(p.Step(in, now += 100'000, 1e-4));
  }
}
BENCHMARK(BM_SteeringPlantStep);

void BM_HilSineClosedLoop10s(benchmark::State& state) {
  sim::SimConfig c;
  c.load.kind = sim::LoadKind::kHil;
  c.duration_s = 10.0;
  for (auto _ : state) benchmark::DoNotOptimize(sim::RunSimulation(c).series.t_s.size());
  state.counters["realtime_factor"] =
      benchmark::Counter(10.0 * state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_HilSineClosedLoop10s)->Unit(benchmark::kMillisecond);

// Path tracking on the field: the whole Test 2 line at 5.5 km/h (65.5 s simulated): tractor,
// GNSS/INS node, chained-form tracker, EHPV with the full controller, field load.
void BM_FieldTest2PathTracking(benchmark::State& state) {
  sim::SimConfig c;
  c.pump_flow_lpm = 12.0;
  c.ecu.controller.dead_time = true;
  c.ecu.controller.dead_band = true;
  c.ecu.controller.static_friction = true;
  c.load.kind = sim::LoadKind::kField;
  c.field.enabled = true;
  c.field.speed_kmh = 5.5;
  c.field.tractor.disturbances = true;
  c.field.path.kind = sim::PathKind::kTest2;
  c.duration_s = 90.0;
  double simulated = 0.0;
  for (auto _ : state) {
    const auto r = sim::RunSimulation(c);
    if (!r.path_completed) state.SkipWithError("the path was not completed");
    simulated += r.duration_s;
  }
  state.counters["realtime_factor"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_FieldTest2PathTracking)->Unit(benchmark::kMillisecond);

// One path-tracker law step on Test 1 (projection of the predicted pose included for the
// delay-compensated law; the chained form's projection is the node's, outside Step).
void BM_TrackerStepChainedForm(benchmark::State& state) {
  const guidance::Path path = guidance::MakeTest1Path();
  const guidance::ChainedFormTracker law{guidance::ChainedFormParams{}};
  int i = 0;
  for (auto _ : state) {
    const auto m = path.At(std::fmod(++i * 0.05, path.length_m()));
    benchmark::DoNotOptimize(law.Step({0.1 * std::sin(i * 0.01), 0.02, m.curvature_per_m, 0.0}));
  }
}
BENCHMARK(BM_TrackerStepChainedForm);

void BM_TrackerStepDelayCompensated(benchmark::State& state) {
  const guidance::Path path = guidance::MakeTest1Path();
  guidance::DelayCompensatedParams p;
  p.prediction_s = 0.37;
  p.max_bandwidth_rad_per_s = 1.2222;
  guidance::DelayCompensatedTracker law{p};
  int i = 0;
  for (auto _ : state) {
    const double s = std::fmod(++i * 0.05, path.length_m() - 1.0);
    const auto m = path.At(s);
    benchmark::DoNotOptimize(law.Step(path, {m.x_m, m.y_m + 0.1 * std::sin(i * 0.01), m.heading_rad}, 1.5, i * 0.1, s));
  }
}
BENCHMARK(BM_TrackerStepDelayCompensated);

}  // namespace

BENCHMARK_MAIN();
