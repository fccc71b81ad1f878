// ClosedFormOptions: every setting of the closed-form initialisation, with its default and unit.
//
// The closed form (closed_form_calibration.hpp) estimates R_cr, t_cr, the scale s and the time
// offset tau from nothing but the data. Its settings fall into five groups:
//
//   time offset   the window searched for tau, the coarse grid step and the tolerance of the
//                 golden-section refinement around the best grid point;
//   scale         free (monocular egomotion) or fixed to 1 (metric egomotion: fiducial, stereo);
//   noise         the floor added to every ego-velocity standard deviation: it stands for what
//                 the ego-velocity covariance does not contain (the camera velocity's own error,
//                 unmodelled motion between the spline's knots) and keeps the weights finite for a
//                 frame that reports a near-zero covariance;
//   robustness    Huber reweighting of the frames and the test that rejects a frame as an outlier,
//                 both on residuals whitened by the frame's covariance and divided by a robust
//                 scale (the median residual), so a covariance that is wrong by a constant factor
//                 changes neither;
//   acceptance    the least number of usable frames and the excitation thresholds below which the
//                 window is reported degenerate.
#pragma once

#include <cstddef>
#include <string>

#include "radcal/core/time.hpp"

namespace radcal::calib {

struct ClosedFormOptions {
  // --- time offset ----------------------------------------------------------------------------
  /// tau is searched in [-window, +window] [s] (thesis: a fraction of a second between two
  /// clocks). In seconds like the batch's window (BatchCalibrationOptions::time_offset_window_s)
  /// and the offset it bounds, which every result holds as a double.
  double time_offset_window_s = 0.25;
  /// Step of the coarse grid. It must be shorter than half the period of the fastest motion, or
  /// the grid can step over the minimum; 10 ms is a twentieth of a 5 Hz wobble.
  Duration time_offset_grid_step = std::chrono::milliseconds(10);
  /// The golden-section search around the best grid point stops below this bracket width.
  Duration time_offset_tolerance = std::chrono::microseconds(50);

  // --- scale ------------------------------------------------------------------------------------
  /// True: the egomotion is metric and s = 1 is not estimated.
  bool metric = false;

  // --- noise ------------------------------------------------------------------------------------
  /// Added in quadrature to each ego-velocity standard deviation [m/s].
  double velocity_sigma_floor_mps = 0.02;

  // --- robustness -------------------------------------------------------------------------------
  /// Huber threshold on the norm of a frame's whitened, robustly scaled residual.
  double huber_threshold = 2.0;
  /// A frame whose squared whitened, robustly scaled residual exceeds this is rejected as an
  /// outlier: 16.27 is the 99.9 % quantile of chi^2 with 3 degrees of freedom.
  double outlier_chi2 = 16.27;
  /// Reweighting passes of the linear solve at each tau, and of the constrained refinement.
  int linear_iterations = 4;
  int refinement_iterations = 10;

  // --- acceptance -------------------------------------------------------------------------------
  /// Least number of ego-velocity frames that fall inside the camera trajectory for every tau of
  /// the window (four times the 12 unknowns; far more are needed for a good estimate).
  std::size_t min_frames = 48;
  /// The window is degenerate when some combination of the parameters has a standard deviation
  /// above these (measured in units of them): the precision the later refinement needs to start
  /// from. Rotation [rad], translation [m], relative scale, time offset [s].
  double max_rotation_sigma_rad = 0.035;  // 2 deg
  double max_translation_sigma_m = 0.05;
  double max_relative_scale_sigma = 0.02;
  double max_time_offset_sigma_s = 0.005;

  /// Checks every value; on failure writes "closed_form.<field> ..." to *error (if not null).
  bool IsValid(std::string* error) const;

  /// Every setting, one "name = value" per line, for logs and reports.
  std::string Describe() const;
};

}  // namespace radcal::calib
