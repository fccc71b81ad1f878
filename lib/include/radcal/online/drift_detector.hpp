// DriftDetector: whether the mounting has moved since the active calibration was made.
//
// Each accepted window is compared with the active calibration (the reference):
//   d = (Log(R_new R_ref^T), t_new - t_ref, tau_new - tau_ref)          (Minus, 7-dim)
//   chi^2 = (S^T d)^T (S^T (P_new + P_ref) S)^-1 (S^T d),  dof = columns of S,
// where S is an orthonormal basis of the directions BOTH estimates identified (CommonSubspace):
// a direction held at the extrinsic prior in either carries the prior's value, not a measurement,
// and never counts. The covariances add because the window's noise and the reference's are
// independent (the reference fused other data, or the same data only in a window that overlaps:
// then the sum overstates the spread and the test is a little lenient).
//
// A window differs when chi^2 exceeds the chi-square quantile at `significance` (default 0.999:
// one window in a thousand of an unchanged mounting passes it by chance) AND the difference on S
// exceeds at least one magnitude floor (rotation angle, translation length, time offset): a
// reference fused from an hour of data is so precise that statistically significant changes of
// 0.1 deg are everyday (thermal bending, a camera's focus breathing) and are no reason to
// recalibrate.
//
// Hysteresis. One differing window is a suspicion, `confirmations` (default 2) consecutive
// differing windows that agree with each other (the later ones do not differ from the fusion of
// the earlier suspects) confirm drift; a window consistent with the reference clears the suspicion,
// and a differing window that disagrees with the suspects starts a new suspicion. So a knock
// (large, lasting) is confirmed at its second window, a single bad window is not, and the
// candidate calibration handed on at confirmation is the fusion of the agreeing suspects. A slow
// creep is seen by accumulation: the reference is the fusion of every consistent window, which one
// more window barely moves, so the difference grows with the creep until it crosses the threshold
// and a floor.
//
// Sliding windows that overlap share data, so their noise is correlated: a chance excursion that
// makes one window differ makes the next more likely to differ as well, and two confirmations
// then protect less than two independent windows would. With windows that overlap by a fraction
// f of their span, `confirmations` of about 1 + 1 / (1 - f) restores the protection (the floors
// are what keeps a precise reference from confirming on noise in any case).
//
// The scale is no mounting property (calibration_estimate.hpp): it never drifts and is never
// tested.
#pragma once

#include <string>

#include "radcal/online/calibration_estimate.hpp"
#include "radcal/online/calibration_fusion.hpp"

namespace radcal::online {

struct DriftDetectorOptions {
  /// Probability that an unchanged mounting stays below the chi-square threshold, in (0, 1).
  double significance = 0.999;
  /// Magnitude floors; a difference counts only when it exceeds one of them.
  double min_rotation_rad = 0.008726646259971648;  // 0.5 deg
  double min_translation_m = 0.02;
  double min_time_offset_s = 0.005;
  /// Consecutive agreeing differing windows that confirm drift (>= 1).
  int confirmations = 2;

  bool IsValid(std::string* error) const;
  /// One line with every option, for logs.
  std::string Describe() const;
};

/// One comparison of an estimate with a reference.
struct DriftTest {
  /// Dimension of the common identified subspace (0: nothing to compare, never differs).
  int degrees_of_freedom = 0;
  double chi_square = 0.0;
  /// The chi-square quantile at the significance for degrees_of_freedom.
  double threshold = 0.0;
  /// |d| on the common subspace per group [rad, m, s].
  double rotation_rad = 0.0;
  double translation_m = 0.0;
  double time_offset_s = 0.0;
  bool significant = false;    // chi_square > threshold
  bool exceeds_floor = false;  // one of the magnitudes above its floor
  bool differs = false;        // both

  /// "chi2 31.2 > 24.3 (7 dof), |rot| 2.01 deg, |t| 50.3 mm, |tau| 0.12 ms: differs".
  std::string Describe() const;
};

/// What one window did to the detector.
enum class DriftDecision {
  kConsistent,  // no suspicion (before or after)
  kCleared,     // a suspicion existed and this window cleared it
  kSuspected,   // this window differs; not yet confirmed
  kConfirmed    // drift confirmed with this window
};

/// "consistent", "cleared", "suspected", "confirmed".
const char* ToString(DriftDecision decision);

struct DriftUpdate {
  DriftDecision decision = DriftDecision::kConsistent;
  /// The window against the reference.
  DriftTest test;
  /// Consecutive agreeing differing windows, this one included (0 when consistent).
  int suspects = 0;
};

class DriftDetector {
 public:
  /// `options` must be valid (asserted).
  explicit DriftDetector(const DriftDetectorOptions& options = {});

  /// Compares `estimate` with `reference`; no state.
  DriftTest Compare(const CalibrationEstimate& estimate,
                    const CalibrationEstimate& reference) const;

  /// Compares an accepted window with the reference and advances the hysteresis. After
  /// kConfirmed the suspects stay available (candidate()) until Reset() or the next Update.
  DriftUpdate Update(const CalibrationEstimate& window, const CalibrationEstimate& reference);

  /// Forgets every suspicion (after a new reference was adopted).
  void Reset();
  /// Resumes a suspicion after a restart: `suspects` (>= 1, asserted) agreeing windows whose
  /// fusion is `candidate`.
  void Resume(const CalibrationEstimate& candidate, int suspects);

  /// Consecutive agreeing differing windows so far.
  int suspects() const { return suspects_; }
  /// The fusion of the current suspects (empty without a suspicion): the candidate calibration.
  const CalibrationFusion& candidate() const { return candidate_; }

  const DriftDetectorOptions& options() const { return options_; }

 private:
  DriftDetectorOptions options_;
  CalibrationFusion candidate_;
  int suspects_ = 0;
};

}  // namespace radcal::online
