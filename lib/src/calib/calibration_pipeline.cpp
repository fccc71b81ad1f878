#include "radcal/calib/calibration_pipeline.hpp"

#include <cmath>
#include <cstdio>
#include <string>
#include <utility>

#include "radcal/calib/batch_calibrator.hpp"
#include "radcal/calib/camera_velocity.hpp"
#include "radcal/calib/closed_form_calibration.hpp"
#include "radcal/radar/ego_velocity_estimator.hpp"

namespace radcal::calib {
namespace {

void Report(const CalibrationOptions& options, const std::string& message) {
  if (options.progress) options.progress(message);
}

// The closed form works on whole-frame velocities: every frame with a spatial (3D) estimate.
// Planar estimates (radars that report z = 0) carry no vertical velocity and are left out.
std::vector<ClosedFormRadarSample> RadarVelocities(const std::vector<RadarFrame>& frames,
                                                   const radar::EgoVelocityOptions& options) {
  radar::EgoVelocityEstimator estimator(options);
  radar::EgoVelocityResult ego;
  std::vector<ClosedFormRadarSample> samples;
  samples.reserve(frames.size());
  for (const RadarFrame& frame : frames) {
    estimator.Estimate(frame, &ego);
    if (!radar::HasEstimate(ego.status) || ego.planar) continue;
    samples.push_back({frame.stamp, ego.v_r_mps, ego.covariance_v_r});
  }
  return samples;
}

CalibrationParameters ParametersOf(const ClosedFormResult& closed_form) {
  CalibrationParameters parameters;
  parameters.T_cr = geometry::SE3<double>{closed_form.R_cr, closed_form.t_cr_m};
  parameters.time_offset_s = closed_form.time_offset_s;
  parameters.scale = closed_form.scale;
  return parameters;
}

// `value` with `decimals` digits after the point, for progress lines.
std::string Fixed(double value, int decimals) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*f", decimals, value);
  return buffer;
}

}  // namespace

bool CalibrationOptions::IsValid(std::string* error) const {
  if (!batch.IsValid(error)) return false;
  ClosedFormOptions synced = closed_form;
  synced.metric = batch.metric;
  synced.time_offset_window = DurationFromSeconds(batch.time_offset_window_s);
  if (!synced.IsValid(error)) return false;
  if (initial_guess.has_value()) {
    const CalibrationParameters& g = *initial_guess;
    if (!g.T_cr.R.allFinite() || !g.T_cr.t.allFinite() || !std::isfinite(g.time_offset_s) ||
        !(g.scale > 0.0) || !std::isfinite(g.scale)) {
      if (error != nullptr) *error = "initial guess: non-finite values or scale <= 0";
      return false;
    }
  }
  return true;
}

const char* ToString(InitialGuessSource source) {
  switch (source) {
    case InitialGuessSource::kClosedForm:
      return "closed_form";
    case InitialGuessSource::kUser:
      return "user";
    case InitialGuessSource::kPrior:
      return "prior";
    case InitialGuessSource::kNone:
      return "none";
  }
  return "?";
}

CalibrationReport Calibrate(const std::vector<RadarFrame>& radar_frames,
                            const std::vector<StampedPose>& camera_poses,
                            const CalibrationOptions& options) {
  CalibrationReport report;
  report.result.counts.radar_frames_total = radar_frames.size();
  if (std::string why; !options.IsValid(&why)) {
    report.result.message = "options: " + why;
    return report;
  }

  ClosedFormOptions closed_form_options = options.closed_form;
  closed_form_options.metric = options.batch.metric;
  closed_form_options.time_offset_window = DurationFromSeconds(options.batch.time_offset_window_s);

  Report(options, "closed form: radar ego-velocity of " + std::to_string(radar_frames.size()) +
                      " frames, camera spline of " + std::to_string(camera_poses.size()) +
                      " poses");
  const std::vector<ClosedFormRadarSample> velocities =
      RadarVelocities(radar_frames, options.batch.ego_velocity);
  Result<CameraVelocity> camera = CameraVelocity::Fit(camera_poses);
  if (!camera.ok()) {
    report.closed_form_error = "camera spline: " + camera.error().ToString();
  } else {
    Result<ClosedFormResult> closed_form =
        SolveClosedForm(*camera, velocities, closed_form_options);
    if (closed_form.ok()) {
      report.closed_form = std::move(*closed_form);
    } else {
      report.closed_form_error = closed_form.error().ToString();
    }
  }
  if (report.closed_form.has_value()) {
    const ClosedFormResult& cf = *report.closed_form;
    Report(options, std::string("closed form: ") + ToString(cf.status) + ", tau " +
                        Fixed(1e3 * cf.time_offset_s, 1) + " ms, scale " + Fixed(cf.scale, 4));
  } else {
    Report(options, "closed form: no answer (" + report.closed_form_error + ")");
  }

  // The start of the batch problem, in order of trust: the user's guess, a non-degenerate closed
  // form, the prior's extrinsic with the closed form's tau and scale where it has them.
  const bool closed_form_usable =
      report.closed_form.has_value() && report.closed_form->status != ClosedFormStatus::kDegenerate;
  if (options.initial_guess.has_value()) {
    report.initial_guess_source = InitialGuessSource::kUser;
    report.initial_guess = *options.initial_guess;
  } else if (closed_form_usable) {
    report.initial_guess_source = InitialGuessSource::kClosedForm;
    report.initial_guess = ParametersOf(*report.closed_form);
  } else if (options.batch.prior.has_value()) {
    report.initial_guess_source = InitialGuessSource::kPrior;
    report.initial_guess.T_cr = options.batch.prior->T_cr;
    if (report.closed_form.has_value()) {
      report.initial_guess.time_offset_s = report.closed_form->time_offset_s;
      report.initial_guess.scale = options.batch.metric ? 1.0 : report.closed_form->scale;
    }
  } else if (report.closed_form.has_value()) {
    // Degenerate and nothing else to go on: no batch solve can make the window identifiable, and
    // a number from it would look like an answer. Report the closed form's diagnosis instead.
    const ClosedFormResult& cf = *report.closed_form;
    report.result.status = CalibrationStatus::kDegenerate;
    report.result.parameters = ParametersOf(cf);
    report.result.message =
        "the motion does not excite every parameter: " + cf.degeneracy.description +
        " (give a prior with --prior, or record more varied motion)";
    report.result.counts.radar_frames_used = cf.frames_used;
    report.result.counts.radar_frames_rejected = cf.frames_rejected;
    report.result.counts.camera_poses_used = camera_poses.size();
    return report;
  } else {
    report.result.message = "no initial guess: the closed form failed (" +
                            report.closed_form_error + ") and no guess or prior was given";
    return report;
  }

  Report(options, std::string("batch: ") + ToString(options.batch.radar_residual) + " residual, " +
                      Fixed(1e3 * ToSeconds(options.batch.knot_spacing), 0) +
                      " ms knots, start from " + ToString(report.initial_guess_source));
  report.result = CalibrateBatch(radar_frames, camera_poses, report.initial_guess, options.batch);
  Report(options, std::string("batch: ") + ToString(report.result.status) + " after " +
                      Fixed(report.result.solver.total_time_s, 2) + " s");

  return report;
}

}  // namespace radcal::calib
