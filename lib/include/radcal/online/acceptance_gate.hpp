// AcceptanceGate: whether one window's calibration is good enough to be used at all.
//
// A daemon calibrates window after window, and most windows of a vehicle or a handheld rig are
// poor: the motion was weak, the scene full of people, the camera lost track. The batch already
// refuses what it cannot identify (calib::CalibrationResult::status); the gate adds what a
// calibration that is merely identifiable still needs before it may touch the active one:
//   - status ok (failed and degenerate windows are rejected with the pipeline's own message);
//   - a finite covariance of the 7 mounting parameters;
//   - the static-scene check did not refuse the window (CalibrationReport::static_scene_refused:
//     the trajectory and the calibration did not explain the radar's geometry);
//   - a whitened radar residual RMS in a plausible range: about 1 when the noise model fits; far
//     above, the data hold something the model does not (moving scene, wrong time base); far
//     below, the assumed noise is too large and the covariance too pessimistic to trust;
//   - standard deviations below the limits, per group the largest over its three axes (rotation,
//     translation) and the time offset's. The standard deviations are those of the identified
//     directions (calibration_estimate.hpp): a direction held at the extrinsic prior carries the
//     prior's variance, which says nothing of the window, so it neither fails nor passes the gate.
// The checks run in that order and the first that fails is the verdict. Every verdict has a
// stable code (RejectionReason, ToString gives a snake_case name for counters and logs) and a
// sentence for a person.
#pragma once

#include <string>

#include "radcal/calib/calibration_pipeline.hpp"

namespace radcal::online {

struct AcceptanceGateOptions {
  /// Largest standard deviation over the three rotation axes [rad] (0.5 deg).
  double max_rotation_stddev_rad = 0.008726646259971648;
  /// Largest standard deviation over the three components of t_cr [m].
  double max_translation_stddev_m = 0.02;
  /// Standard deviation of the time offset [s].
  double max_time_offset_stddev_s = 0.002;
  /// Plausible range of the whitened radar residual RMS (calib::ResidualStatistics).
  double min_radar_whitened_rms = 0.5;
  double max_radar_whitened_rms = 2.0;

  bool IsValid(std::string* error) const;
  /// One line with every option, for logs.
  std::string Describe() const;
};

/// Why a window was rejected. The numbers are stable (counters are indexed by them); new reasons
/// are added before kCount.
enum class RejectionReason {
  kNone = 0,              // accepted
  kFailed,                // status failed
  kDegenerate,            // status degenerate
  kNoCovariance,          // ok, but no finite 7 x 7 covariance
  kStaticSceneRefused,    // CalibrationReport::static_scene_refused
  kResidualTooLow,        // whitened radar RMS below the range
  kResidualTooHigh,       // whitened radar RMS above the range (or not finite)
  kRotationUncertain,     // rotation stddev above the limit
  kTranslationUncertain,  // translation stddev above the limit
  kTimeOffsetUncertain,   // time offset stddev above the limit
  kInvalidWindow,         // the window's bounds are reversed (set by the supervisor)
  kRejectedByOperator,    // a drift candidate discarded by CalibrationSupervisor::Reject
  kCount
};

inline constexpr int kRejectionReasonCount = static_cast<int>(RejectionReason::kCount);

/// "none", "failed", "degenerate", "no_covariance", "static_scene_refused", "residual_too_low",
/// "residual_too_high", "rotation_uncertain", "translation_uncertain", "time_offset_uncertain",
/// "invalid_window", "rejected_by_operator".
const char* ToString(RejectionReason reason);

struct Verdict {
  bool accepted = false;
  RejectionReason reason = RejectionReason::kNone;
  /// For a person: why rejected, with the numbers, or what was accepted.
  std::string message;
};

class AcceptanceGate {
 public:
  /// `options` must be valid (asserted).
  explicit AcceptanceGate(const AcceptanceGateOptions& options = {});

  Verdict Evaluate(const calib::CalibrationReport& report) const;

  const AcceptanceGateOptions& options() const { return options_; }

 private:
  AcceptanceGateOptions options_;
};

}  // namespace radcal::online
