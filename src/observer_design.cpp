// The compiled mode's observer design for double (include/cablestiff/compiled.hpp).
#include "cablestiff/control/observer_design.hpp"

namespace cablestiff {
CABLESTIFF_OBSERVER_DESIGN_INSTANCES()
}  // namespace cablestiff
