// The compiled mode's one-sample map of the sampled torque loop (include/cablestiff/compiled.hpp).
#include "cablestiff/analysis/sampled_loop.hpp"

namespace cablestiff {
CABLESTIFF_FOR_EACH_OBSERVER(CABLESTIFF_SAMPLED_LOOP_INSTANCES, , ::cablestiff::DriveMode::torque)
}  // namespace cablestiff
