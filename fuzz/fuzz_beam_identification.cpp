// libFuzzer target: identifyBeam (identification/beam.hpp) on arbitrary records. The
// input is read as doubles: the sampling step [s], then the samples [m]. An accepted
// record must give finite figures.

#include <stdexcept>

#include "cablestiff/identification/beam.hpp"
#include "fuzz_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const unsigned char* data, std::size_t size) {
  using namespace cablestiff;
  std::vector<double> v = fuzz::doubles(data, size);
  if (v.empty()) return 0;
  const double dt = v.front();
  v.erase(v.begin());
  BeamIdentification r;
  try {
    r = identifyBeam(v, dt);
  } catch (const std::invalid_argument&) {
    return 0;
  }
  fuzz::requireFinite("f_damped", r.f_damped);
  fuzz::requireFinite("zeta", r.zeta);
  fuzz::requireFinite("zeta_spread", r.zeta_spread);
  fuzz::requireFinite("f_undamped", r.f_undamped);
  fuzz::requireFinite("k", r.beam.k);
  fuzz::requireFinite("m", r.beam.m);
  fuzz::requireFinite("b", r.beam.b);
  return 0;
}
