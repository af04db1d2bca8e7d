#pragma once
/// @file analysis/mechanism_compliance.hpp
/// One channel of a mechanism's linearised loop (mechanism/loop_linearization.hpp) as the
/// state-space model the stiffness figures (analysis/compliance.hpp) and the chatter
/// lobes (analysis/chatter.hpp) take: the TCP compliance from the tip force along
/// direction `from` to the TCP's deflection along direction `to`,
///   G(s) = C_to (sI - A)^-1 B_f,from  [m/N]
/// (docs/mechanisms.md, "Frequency responses").

#include <sstream>
#include <stdexcept>

#include "cablestiff/analysis/linear.hpp"
#include "cablestiff/mechanism/loop_linearization.hpp"

namespace cablestiff {

/// @throws std::invalid_argument for a direction outside [0, d).
inline LinearModel tcpComplianceModel(const MechanismLoopLinearization& lin, int to = 0, int from = 0) {
  const Eigen::Index d = lin.C.rows();
  for (const int j : {to, from})
    if (j < 0 || j >= d) {
      std::ostringstream os;
      os << "cablestiff: tcpComplianceModel: direction " << j << " outside the loop's 0.." << d - 1;
      throw std::invalid_argument(os.str());
    }
  LinearModel G;
  G.A = lin.A;
  G.B = {lin.B_force.col(from)};
  G.C = lin.C.row(to);
  return G;
}

}  // namespace cablestiff
