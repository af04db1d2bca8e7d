// libFuzzer target: identifyCableAndDrives (identification/drives.hpp) on arbitrary
// records. The input is read as doubles: the trim [s], the bootstrap block [s] and the
// filter cut-off [Hz], then rows of 14 values, the 7 columns of sweep 1 (t, x, x_n, phi1,
// phi2, i1, i2) followed by those of sweep 2. Two bootstrap replicates keep a run short.
// Accepted records must give finite estimates and intervals (the identified parameters
// are those estimates).

#include <stdexcept>

#include "cablestiff/identification/drives.hpp"
#include "fuzz_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const unsigned char* data, std::size_t size) {
  using namespace cablestiff;
  const std::vector<double> v = fuzz::doubles(data, size);
  if (v.size() < 3) return 0;
  RegressionOptions o;
  o.trim = v[0], o.block = v[1], o.cutoff = v[2];
  o.replicates = 2;
  o.simex_replicates = 1;
  DriveSweepRecord s[2];
  for (std::size_t k = 3; k + 14 <= v.size(); k += 14)
    for (int j = 0; j < 2; ++j)
      for (int c = 0; c < 7; ++c) {
        std::vector<double>* columns[] = {&s[j].t,    &s[j].x,  &s[j].x_n, &s[j].phi1,
                                          &s[j].phi2, &s[j].i1, &s[j].i2};
        columns[c]->push_back(v[k + 7 * j + c]);
      }
  CableDriveIdentification id;
  try {
    id = identifyCableAndDrives(Parameters<double>{}, s[0], s[1], o);
  } catch (const std::invalid_argument&) {
    return 0;
  }
  const Regression& g = id.regression;
  for (const Estimate& e : g.unknowns) {
    fuzz::requireFinite("estimate", e.value);
    fuzz::requireFinite("ls_std_error", e.ls_std_error);
    fuzz::requireFinite("ci_low", e.ci_low);
    fuzz::requireFinite("ci_high", e.ci_high);
    fuzz::requireFinite("noise_bias", e.noise_bias);
  }
  fuzz::requireFinite("residual_rms", g.residual_rms);
  fuzz::requireFinite("y_rms", g.y_rms);
  fuzz::requireFinite("condition", g.condition);
  fuzz::requireFinite("x_n noise 1", id.x_n_noise[0]);
  fuzz::requireFinite("x_n noise 2", id.x_n_noise[1]);
  return 0;
}
