// The compiled mode's excitation of the uncontrolled variants (include/cablestiff/compiled.hpp).
#include "cablestiff/analysis/variants.hpp"

namespace cablestiff {
CABLESTIFF_VARIANT_INSTANCES()
}  // namespace cablestiff
