#pragma once
/// @file sim/mechanism_loop.hpp
/// Runs a mechanism's continuous loop (mechanism/continuous_loop.hpp) and records it
/// (docs/mechanisms.md, "The cascade"). Needs SUNDIALS (sim/integrator.hpp).

#include <utility>
#include <vector>

#include "cablestiff/mechanism/continuous_loop.hpp"
#include "cablestiff/mechanism/run_record.hpp"
#include "cablestiff/series.hpp"
#include "cablestiff/sim/integrator.hpp"

namespace cablestiff {

/// Integrates `loop` from its rest for `duration` [s], restarting at `breakpoints` (the
/// reference's), and records every `record_period` [s] the columns of MechanismRunRecord
/// (mechanism/run_record.hpp).
/// @throws InfeasibleTensionsAt where the cascade finds no tensions; IntegrationError.
template <class Loop>
Series simulateMechanismLoop(Loop loop, double duration, std::vector<double> breakpoints, double record_period,
                             const IntegratorOptions& options = {}) {
  MechanismRunRecord record(loop.plant());
  const typename Loop::State x0 = loop.restState();
  Loop probe = loop;  // evaluates the laws and the plant's forces at the recorded states
  integrateObserved(std::move(loop), 0.0, x0, sampleTimes(duration, record_period), std::move(breakpoints), options,
                    [&](double t, const typename Loop::State& x) {
                      typename Loop::State dx;
                      probe.rhs(t, x, dx);
                      record.add(t, probe.reference(t), probe.plantData(), probe.output().currents);
                    });
  return record.series();
}

}  // namespace cablestiff
