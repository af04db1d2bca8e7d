#pragma once
/// @file analysis/mechanism_compliance.hpp
/// One channel of a mechanism's linearised loop or plant (mechanism/loop_linearization.hpp,
/// mechanism/plant_linearization.hpp) in the forms the stand's analyses take, from
/// direction `from` to direction `to` (docs/mechanisms.md, "Frequency responses"):
///   the TCP compliance     G(s) = C_to (sI - A)^-1 B_f,from [m/N], as the state-space
///                          model of the stiffness figures (analysis/compliance.hpp) and
///                          the chatter lobes (analysis/chatter.hpp);
///   reference to TCP       H(s) on a frequency grid, as a measured response
///                          (analysis/frequency_response.hpp): H = I + C (sI - A)^-1 (...)
///                          has a direct term, which a LinearModel does not hold.

#include <sstream>
#include <stdexcept>
#include <vector>

#include "cablestiff/analysis/linear.hpp"
#include "cablestiff/mechanism/loop_linearization.hpp"

namespace cablestiff {

namespace detail {
/// @throws std::invalid_argument naming `function` for a direction outside [0, d).
inline void requireDirections(const MechanismLoopLinearization& lin, int to, int from, const char* function) {
  const Eigen::Index d = lin.C.rows();
  for (const int j : {to, from})
    if (j < 0 || j >= d) {
      std::ostringstream os;
      os << "cablestiff: " << function << ": direction " << j << " outside the linearisation's directions [0, " << d
         << ")";
      throw std::invalid_argument(os.str());
    }
}
}  // namespace detail

/// @throws std::invalid_argument for a direction outside [0, d).
inline LinearModel tcpComplianceModel(const MechanismLoopLinearization& lin, int to = 0, int from = 0) {
  detail::requireDirections(lin, to, from, "tcpComplianceModel");
  LinearModel G;
  G.A = lin.A;
  G.B = {lin.B_force.col(from)};
  G.C = lin.C.row(to);
  return G;
}

/// H_to,from(j 2 pi f) at each frequency f [Hz] of the grid.
/// @throws std::invalid_argument for a direction outside [0, d).
inline FrequencyResponse referenceToTcpResponse(const MechanismLoopLinearization& lin, const std::vector<double>& f,
                                                int to = 0, int from = 0) {
  detail::requireDirections(lin, to, from, "referenceToTcpResponse");
  FrequencyResponse H;
  H.f = f;
  for (const double fk : f) H.H.push_back(referenceToTcp(lin, fk)(to, from));
  return H;
}

}  // namespace cablestiff
