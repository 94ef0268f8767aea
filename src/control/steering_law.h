// The steering controller the ECU runs, chosen by SteeringControllerParams::kind (scenario key
// controller.kind): "thesis" (control/steering_controller.h, the default: the thesis's P + DT +
// DB + SF, used for every reproduction) or "smith" (control/smith_controller.h, the
// delay-aware controller beyond the thesis). Both are constructed (and validated) up front, so
// switching costs no allocation; Step forwards to the selected one.
// Inputs, outputs: those of SteeringController. Step is pure: no allocation, no I/O, no clock.
#pragma once

#include "control/smith_controller.h"
#include "control/steering_controller.h"

namespace ehsteer::control {

const char* ToString(ControllerKind kind);

class SteeringLaw {
 public:
  explicit SteeringLaw(const SteeringControllerParams& params) : thesis_(params), smith_(params) {}
  SteeringControllerOutputs Step(const SteeringControllerInputs& in, double dt_s) {
    return kind() == ControllerKind::kSmith ? smith_.Step(in, dt_s) : thesis_.Step(in, dt_s);
  }
  void Reset() {
    thesis_.Reset();
    smith_.Reset();
  }
  ControllerKind kind() const { return thesis_.params().kind; }
  const SteeringControllerParams& params() const { return thesis_.params(); }

 private:
  SteeringController thesis_;
  SmithController smith_;
};

}  // namespace ehsteer::control
