// The controller and the plant allocate nothing per step: a counting global operator new.
#include <atomic>
#include <cstdlib>
#include <new>

#include <gtest/gtest.h>

#include "common/test/counting_allocator.h"

#include "control/eps_controller.h"
#include "control/smith_controller.h"
#include "control/steering_controller.h"
#include "plant/steering_plant.h"
#include "sim/hil_simulation.h"


namespace ehsteer {
namespace {

TEST(NoAllocationTest, ControllerStepAllocatesNothing) {
  control::SteeringController c{control::SteeringControllerParams{}};
  const long before = testing::AllocationCount();
  for (int i = 0; i < 10000; ++i) c.Step({std::sin(i * 1e-2), 0.0, true}, 0.01);
  EXPECT_EQ(testing::AllocationCount(), before);
}

TEST(NoAllocationTest, SmithControllerStepAllocatesNothing) {
  control::SteeringControllerParams p;
  p.kind = control::ControllerKind::kSmith;
  control::SmithController c{p};
  control::SteeringControllerParams h;
  h.direction = control::DirectionDetection::kHysteresis;
  control::SteeringController t{h};
  const long before = testing::AllocationCount();
  for (int i = 0; i < 10000; ++i) {
    c.Step({5.0 * std::sin(i * 1e-2), 0.0, true}, 0.01);
    t.Step({5.0 * std::sin(i * 1e-2), 0.0, true}, 0.01);
  }
  EXPECT_EQ(testing::AllocationCount(), before);
}

TEST(NoAllocationTest, DelayAwareEpsControllerStepAllocatesNothing) {
  control::EpsControllerParams p;
  p.kind = control::EpsControllerKind::kDelayAware;
  control::EpsController c{p};
  const long before = testing::AllocationCount();
  for (int i = 0; i < 10000; ++i) c.Step({5.0 * std::sin(i * 1e-3), 0.0, true}, 0.001);
  EXPECT_EQ(testing::AllocationCount(), before);
}

TEST(NoAllocationTest, PlantStepAllocatesNothing) {
  plant::SteeringPlant p{plant::SteeringPlantParams{}};
  plant::SteeringPlantInputs in;
  in.ehpv_block = false;
  const long before = testing::AllocationCount();
  for (int i = 0; i < 20000; ++i) {
    in.ehpv_command = 0.5 * std::sin(i * 1e-3);
    in.eps_torque_nm = 0.1 * std::cos(i * 1e-3);
    in.automatic_mode = (i / 5000) % 2 == 0;
    p.Step(in, static_cast<TimeNs>(i) * 100'000, 1e-4);
  }
  EXPECT_EQ(testing::AllocationCount(), before);
}

// The whole field loop - tractor, GNSS/INS node, path tracker, steering ECU, PVED-CC, plant,
// both buses - allocates nothing once running (the set-up and the log are outside the loop).
TEST(NoAllocationTest, FieldLoopAllocatesNothingOnceRunning) {
  sim::SimConfig c;
  c.ecu.controller.dead_time = true;
  c.ecu.controller.static_friction = true;
  c.ecu.controller.low_pass = control::LowPass::kMeasured;
  c.load.kind = sim::LoadKind::kField;
  c.field.enabled = true;
  c.field.speed_kmh = 5.5;
  c.field.tractor.disturbances = true;
  c.field.path.kind = sim::PathKind::kTest1;
  can::VirtualBus bus1(sim::ChannelParams(1));
  can::VirtualBus bus2(sim::ChannelParams(2));
  sim::HilRig rig(c, bus1, bus2, /*with_ecu=*/true);
  const TimeNs dt = rig.step_ns();
  auto run = [&](TimeNs from, TimeNs to) {
    for (TimeNs t = from; t < to; t += kNsPerMs) {
      bus1.AdvanceTo(t);
      bus2.AdvanceTo(t);
      rig.ServiceNodes(t);
      for (TimeNs s = 0; s < kNsPerMs; s += dt) rig.StepPlant(t + s);
    }
  };
  run(0, 2 * kNsPerS);  // address claims, first fixes, engagement
  ASSERT_TRUE(rig.tracker()->status().tracking);
  const long before = testing::AllocationCount();
  run(2 * kNsPerS, 20 * kNsPerS);
  EXPECT_EQ(testing::AllocationCount(), before);
  EXPECT_GT(rig.tracker()->status().updates, 150u);
}

}  // namespace
}  // namespace ehsteer
