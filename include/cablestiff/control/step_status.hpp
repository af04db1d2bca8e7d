#pragma once
/// @file control/step_status.hpp
/// What a sampled controller's step found: the stand's (control/controller.hpp) and any
/// mechanism's (mechanism/controller.hpp) report the same.

namespace cablestiff {

/// What a step found (all false: a regular sample).
struct StepStatus {
  /// A measured component was not finite, or the measured tip was where the model's
  /// cables cannot reach: the observer predicted without correcting.
  bool measurement_rejected = false;
  /// The interval since the last sample was off Ts by more than interval_tolerance.
  bool interval_off = false;
  /// The time was not finite or did not advance past the last sample: nothing was
  /// computed, the command held.
  bool sample_repeated = false;
  /// The estimate came out not finite or where the model's cables cannot reach: the
  /// step was undone (estimate, filters and time as before it) and the command held.
  bool estimate_invalid = false;
  bool regular() const { return !measurement_rejected && !interval_off && !sample_repeated && !estimate_invalid; }
};

}  // namespace cablestiff
