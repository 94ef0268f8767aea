#include "control/steering_law.h"

namespace ehsteer::control {

const char* ToString(ControllerKind kind) {
  switch (kind) {
    case ControllerKind::kThesis: return "thesis";
    case ControllerKind::kSmith: return "smith";
  }
  return "?";
}

}  // namespace ehsteer::control
