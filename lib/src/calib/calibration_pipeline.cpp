#include "radcal/calib/calibration_pipeline.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "radcal/calib/batch_calibrator.hpp"
#include "radcal/calib/camera_segment.hpp"
#include "radcal/calib/camera_velocity.hpp"
#include "radcal/calib/closed_form_calibration.hpp"
#include "radcal/calib/motion_excitation.hpp"
#include "radcal/calib/static_scene_check.hpp"
#include "radcal/core/median.hpp"
#include "radcal/radar/ego_velocity_estimator.hpp"

namespace radcal::calib {
namespace {

bool Cancelled(const CalibrationOptions& options) {
  return options.batch.cancel_requested != nullptr && options.batch.cancel_requested->load();
}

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

// The scale of one segment with R_cr, t_cr and tau fixed: s v_c = R_cr v_r - omega_c x t_cr is
// linear in s alone, so its weighted least-squares solution is a ratio of two sums. The noisy
// radar velocity stays on the measured side (the camera velocity, from a smoothing spline of many
// poses, is the regressor). Weights are isotropic, as in the closed form's linear fit; frames
// beyond the chi^2 outlier threshold of a first fit (moving-object frames, ego-velocity failures)
// are dropped for a second. Nullopt when too few frames fall inside the segment or the segment
// does not move (the scale of a standing camera is not determined).
std::optional<double> FitSegmentScale(const CameraVelocity& camera,
                                      const std::vector<ClosedFormRadarSample>& radar,
                                      const CalibrationParameters& extrinsic,
                                      const ClosedFormOptions& options) {
  struct Sample {
    Eigen::Vector3d v_c;     // camera units / s
    Eigen::Vector3d metric;  // R_cr v_r - omega_c x t_cr [m/s]
    double weight;
  };
  const Duration tau = DurationFromSeconds(extrinsic.time_offset_s);
  const double floor_sq = options.velocity_sigma_floor_mps * options.velocity_sigma_floor_mps;
  std::vector<Sample> samples;
  for (const ClosedFormRadarSample& r : radar) {
    const std::optional<CameraVelocitySample> c = camera.Evaluate(r.stamp + tau);
    if (!c || !r.v_r_mps.allFinite() || !r.covariance_v_r.allFinite()) continue;
    const Eigen::Vector3d metric =
        extrinsic.T_cr.R * r.v_r_mps - c->omega_c_radps.cross(extrinsic.T_cr.t);
    samples.push_back({c->v_c, metric, 1.0 / (r.covariance_v_r.trace() / 3.0 + floor_sq)});
  }
  const auto fit = [&samples](double max_chi2, double scale,
                              double noise) -> std::optional<double> {
    double xy = 0.0, xx = 0.0;
    std::size_t n = 0;
    for (const Sample& sample : samples) {
      const double chi2 =
          sample.weight * (sample.metric - scale * sample.v_c).squaredNorm() / noise;
      if (chi2 > max_chi2) continue;
      xy += sample.weight * sample.v_c.dot(sample.metric);
      xx += sample.weight * sample.v_c.squaredNorm();
      ++n;
    }
    if (n < 10 || !(xx > 0.0) || !(xy > 0.0)) return std::nullopt;
    return xy / xx;
  };
  const std::optional<double> first = fit(std::numeric_limits<double>::infinity(), 0.0, 1.0);
  if (!first) return std::nullopt;
  // Noise level of the whitened residuals (their chi^2 with 3 dof has median 2.366), robust to the
  // outliers that the threshold is meant to find.
  std::vector<double> chi2;
  chi2.reserve(samples.size());
  for (const Sample& sample : samples) {
    chi2.push_back(sample.weight * (sample.metric - *first * sample.v_c).squaredNorm());
  }
  const double noise =
      std::max(Median(std::move(chi2)) / 2.366, std::numeric_limits<double>::min());
  return fit(options.outlier_chi2, *first, noise);
}

// The closed form's camera splines have the batch's knot spacing, so that the start it gives comes
// from the trajectory the batch refines, and one setting shapes both.
spline::PoseSplineFitOptions CameraSplineOptions(const BatchCalibrationOptions& batch) {
  spline::PoseSplineFitOptions spline_options;
  spline_options.dt = batch.knot_spacing;
  return spline_options;
}

// Starts for the scales of the segments other than the one the closed form ran on (which has
// `extrinsic.scale`), keyed by segment id; a segment without a fit is left to `scale`.
std::vector<SegmentScale> SegmentScales(const std::vector<StampedPose>& camera_poses,
                                        const std::vector<CameraSegment>& segments,
                                        std::size_t closed_form_segment,
                                        const std::vector<ClosedFormRadarSample>& radar,
                                        const CalibrationParameters& extrinsic,
                                        const spline::PoseSplineFitOptions& spline_options,
                                        const ClosedFormOptions& options) {
  std::vector<SegmentScale> scales;
  for (std::size_t k = 0; k < segments.size(); ++k) {
    if (k == closed_form_segment) {
      scales.push_back({segments[k].id, extrinsic.scale});
      continue;
    }
    Result<CameraVelocity> camera =
        CameraVelocity::Fit(segments[k].Poses(camera_poses), spline_options);
    if (!camera.ok()) continue;
    if (const std::optional<double> s = FitSegmentScale(*camera, radar, extrinsic, options)) {
      scales.push_back({segments[k].id, *s});
    }
  }
  return scales;
}

// `value` with `decimals` digits after the point, for progress lines.
std::string Fixed(double value, int decimals) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*f", decimals, value);
  return buffer;
}

// Stage 4: the detections that are no static world point seen again from stage 3's trajectory
// (multipath ghosts above all, static_scene_check.hpp) are removed and the batch solved again from
// stage 3's answer. A refit that fails keeps stage 3's answer, and the message says so.
void RefitOnTheStaticScene(const std::vector<RadarFrame>& radar_frames,
                           const std::vector<StampedPose>& camera_poses,
                           const CalibrationOptions& options, CalibrationReport* report) {
  StaticSceneResult scene = CheckStaticScene(radar_frames, camera_poses, report->result.parameters,
                                             report->azimuth_sigma_rad, report->elevation_sigma_rad,
                                             options.batch.max_camera_gap_s, options.static_scene);
  report->static_scene_message = scene.message;
  report->static_scene_refused = !scene.applied;
  Report(options, "static scene: " + scene.message);
  if (!scene.applied || scene.detections_unsupported == 0) return;
  CalibrationResult refit =
      CalibrateBatch(scene.frames, camera_poses, report->result.parameters, options.batch);
  Report(options, std::string("batch on the static scene: ") + ToString(refit.status) + " after " +
                      Fixed(refit.solver.total_time_s, 2) + " s");
  if (refit.status == CalibrationStatus::kFailed) {
    report->static_scene_message += "; the refit failed (" + refit.message + "), stage 3 kept";
    return;
  }
  refit.counts.detections_off_static_scene = scene.detections_unsupported;
  refit.counts.detections_rejected += scene.detections_unsupported;
  report->result = std::move(refit);
}

// Stages 1-4 (see the header), with options whose Doppler sigma is final.
CalibrationReport CalibrateWithNoise(const std::vector<RadarFrame>& radar_frames,
                                     const std::vector<StampedPose>& camera_poses,
                                     const CalibrationOptions& options, CalibrationReport report) {
  ClosedFormOptions closed_form_options = options.closed_form;
  closed_form_options.metric = options.batch.metric;
  closed_form_options.time_offset_window_s = options.batch.time_offset_window_s;

  Result<std::vector<CameraSegment>> split = SplitCameraSegments(camera_poses);
  if (!split.ok()) {
    report.result.message = split.error().message;
    return report;
  }
  const std::vector<CameraSegment>& segments = *split;
  // The closed form runs on the longest segment: the most motion, the best conditioned start.
  std::size_t longest = 0;
  const auto span = [&camera_poses](const CameraSegment& segment) {
    return camera_poses[segment.end - 1].stamp - camera_poses[segment.begin].stamp;
  };
  for (std::size_t k = 1; k < segments.size(); ++k) {
    if (span(segments[k]) > span(segments[longest])) longest = k;
  }
  const std::string which = segments.size() > 1
                                ? " (camera segment " + std::to_string(segments[longest].id) +
                                      ", the longest of " + std::to_string(segments.size()) + ")"
                                : std::string();
  Report(options, "closed form: radar ego-velocity of " + std::to_string(radar_frames.size()) +
                      " frames, camera spline of " +
                      std::to_string(segments.empty() ? 0 : segments[longest].size()) + " poses" +
                      which);
  const std::vector<ClosedFormRadarSample> velocities =
      RadarVelocities(radar_frames, options.batch.ego_velocity);
  Result<CameraVelocity> camera = CameraVelocity::Fit(
      segments.empty() ? std::vector<StampedPose>{} : segments[longest].Poses(camera_poses),
      CameraSplineOptions(options.batch));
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

  // The motion decides first whether the window can show the extrinsic at all
  // (motion_excitation.hpp: two rotation axes, a varying direction of travel). Without that motion
  // (a car on a plane) and without a prior, the window is degenerate whatever the fits say: the
  // spline through noisy poses wobbles about every axis, and on a 60 s window of a simulated car
  // that wobble made the batch's information look sufficient in 18 of 20 trials, with the radar
  // height "determined" from noise. A start (the user's guess) adds no information; a prior does.
  // Judged only when the closed form had data enough for an answer: a window too short for that
  // fails for want of data, which is what the user must hear first.
  std::optional<MotionExcitation> excitation;
  if (camera.ok()) excitation = MeasureMotionExcitation(*camera);
  const bool motion_sufficient = excitation.has_value() && excitation->Sufficient();
  if (report.closed_form.has_value() && !motion_sufficient && !options.batch.prior.has_value()) {
    const ClosedFormResult& cf = *report.closed_form;
    std::string diagnosis = excitation.has_value() ? excitation->description : std::string();
    if (cf.status == ClosedFormStatus::kDegenerate) {
      diagnosis = cf.degeneracy.description + "; " + diagnosis;
    }
    report.result.status = CalibrationStatus::kDegenerate;
    report.result.parameters = ParametersOf(cf);
    report.result.counts.radar_frames_used = cf.frames_used;
    report.result.counts.radar_frames_rejected = cf.frames_rejected;
    report.result.counts.camera_poses_used = camera_poses.size();
    report.result.message = "the motion does not excite every parameter: " + diagnosis +
                            " (give a prior with --prior, or record more varied motion)";
    return report;
  }

  // The start of the batch problem, in order of trust: the user's guess, a usable closed form (see
  // below), the prior's extrinsic with the closed form's tau and scale where it has them.
  //
  // The closed form's degeneracy thresholds say whether its answer is a good enough start, not
  // whether the window can be calibrated: rotation, scale or offset above them come from slow
  // translation under camera pose noise, which the linear model takes as noise in its regressors.
  // So a degenerate closed form still starts the batch when the motion can show the extrinsic; the
  // batch models the pose noise and its identifiability decides. Measured: agile motion at 0.4 px
  // corner noise, closed-form rotation sigma ~3 deg and scale sigma ~5 %, then every batch ok with
  // mean NEES 7-9. Without that motion (only with a prior, see above) the closed form's extrinsic
  // is fitted to the pose noise along the directions the motion does not show, however confident
  // its status: on 60 s car windows it started the batch up to 160 deg off about the direction of
  // travel, a local minimum the batch kept against the prior. The prior starts the batch then.
  const bool closed_form_usable = report.closed_form.has_value() && motion_sufficient;
  if (closed_form_usable && report.closed_form->status == ClosedFormStatus::kDegenerate) {
    Report(options, "closed form: " + report.closed_form->degeneracy.description +
                        "; the motion can show the extrinsic, so the batch decides");
  }
  // Without the motion, the prior alone knows the directions the motion cannot show: the batch
  // holds them at the prior's values (ExtrinsicPrior::hold_*), so the extrinsic starts at the
  // prior even when the user gave a guess (whose offset and scale are kept).
  CalibrationOptions batch_options = options;
  const bool hold = !motion_sufficient && excitation.has_value() && options.batch.prior.has_value();
  if (hold) {
    // A unit vector, or zero when the window had no motion to judge (nothing to hold then).
    const auto unit = [](const Eigen::Vector3d& v) -> std::optional<Eigen::Vector3d> {
      if (!(v.norm() > 0.5)) return std::nullopt;
      return v;
    };
    ExtrinsicPrior& prior = *batch_options.batch.prior;
    if (!excitation->rotates_about_two_axes) {
      prior.hold_translation_along = unit(excitation->principal_rotation_axis);
    }
    if (!excitation->direction_varies) {
      prior.hold_rotation_about = unit(excitation->principal_travel_direction);
    }
  }
  if (options.initial_guess.has_value() && !hold) {
    report.initial_guess_source = InitialGuessSource::kUser;
    report.initial_guess = *options.initial_guess;
  } else if (options.initial_guess.has_value()) {
    report.initial_guess_source = InitialGuessSource::kPrior;
    report.initial_guess = *options.initial_guess;
    report.initial_guess.T_cr = options.batch.prior->T_cr;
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
  } else {
    report.result.message = "no initial guess: the closed form failed (" +
                            report.closed_form_error + ") and no guess or prior was given";
    return report;
  }

  // The other segments' scales, from the shared extrinsic and offset just chosen. A user's guess
  // keeps the per-segment scales it gives; the metric case has nothing to fit.
  if (!options.batch.metric && segments.size() > 1 && report.initial_guess.segment_scales.empty()) {
    report.initial_guess.segment_scales =
        SegmentScales(camera_poses, segments, longest, velocities, report.initial_guess,
                      CameraSplineOptions(options.batch), closed_form_options);
    for (const SegmentScale& entry : report.initial_guess.segment_scales) {
      Report(options,
             "segment " + std::to_string(entry.segment) + ": scale start " + Fixed(entry.scale, 4));
    }
  }

  Report(options, std::string("batch: ") + ToString(options.batch.radar_residual) + " residual, " +
                      Fixed(1e3 * ToSeconds(options.batch.knot_spacing), 0) +
                      " ms knots, start from " + ToString(report.initial_guess_source));
  if (Cancelled(options)) {
    report.result.status = CalibrationStatus::kFailed;
    report.result.message = "cancelled";
    return report;
  }
  report.result =
      CalibrateBatch(radar_frames, camera_poses, report.initial_guess, batch_options.batch);
  Report(options, std::string("batch: ") + ToString(report.result.status) + " after " +
                      Fixed(report.result.solver.total_time_s, 2) + " s");
  if (report.result.ok() && options.static_scene.enabled && !Cancelled(options)) {
    RefitOnTheStaticScene(radar_frames, camera_poses, batch_options, &report);
  }
  return report;
}

}  // namespace

bool CalibrationOptions::IsValid(std::string* error) const {
  if (!batch.IsValid(error)) return false;
  ClosedFormOptions synced = closed_form;
  synced.metric = batch.metric;
  synced.time_offset_window_s = batch.time_offset_window_s;
  if (!synced.IsValid(error)) return false;
  if (!static_scene.IsValid(error)) return false;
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
  const auto start = std::chrono::steady_clock::now();
  CalibrationReport report;
  report.result.counts.radar_frames_total = radar_frames.size();
  if (std::string why; !options.IsValid(&why)) {
    report.result.message = "options: " + why;
    return report;
  }
  // Stage 0: the Doppler noise, which every later stage's inlier band and weights assume.
  CalibrationOptions measured = options;
  report.doppler_sigma_mps = options.batch.ego_velocity.doppler_sigma_mps;
  if (options.estimate_doppler_noise) {
    Result<radar::DopplerNoiseEstimate> noise = radar::EstimateDopplerNoise(
        radar_frames, options.batch.ego_velocity, options.doppler_noise);
    if (noise.ok()) {
      report.doppler_noise = *noise;
      report.doppler_sigma_mps = noise->sigma_mps;
      measured.batch.ego_velocity.doppler_sigma_mps = noise->sigma_mps;
      // The angle noise, where the recording shows it (fast motion across the line of sight);
      // elsewhere the options' value stands. The batch corrects the Doppler residual for it.
      radar::EgoVelocityOptions& ego = measured.batch.ego_velocity;
      if (noise->azimuth_sigma_rad) ego.azimuth_sigma_rad = *noise->azimuth_sigma_rad;
      if (noise->elevation_sigma_rad) ego.elevation_sigma_rad = *noise->elevation_sigma_rad;
      const auto angle = [](const char* name, double sigma_rad, bool was_measured) {
        return std::string(name) + " " + Fixed(sigma_rad * 180.0 / std::numbers::pi, 2) + " deg" +
               (was_measured ? " measured" : " assumed");
      };
      Report(
          options,
          "Doppler noise: " + Fixed(noise->sigma_mps, 3) + " m/s from " +
              std::to_string(noise->residuals_used) + " static points of " +
              std::to_string(noise->frames_used) + " frames (" +
              Fixed(noise->doppler_only_sigma_mps, 3) + " m/s without angle noise; " +
              angle("azimuth", ego.azimuth_sigma_rad, noise->azimuth_sigma_rad.has_value()) + ", " +
              angle("elevation", ego.elevation_sigma_rad, noise->elevation_sigma_rad.has_value()) +
              ")");
    } else {
      report.doppler_noise_error = noise.error().message;
      Report(options, "Doppler noise: not measured (" + noise.error().message + "), using " +
                          Fixed(report.doppler_sigma_mps, 3) + " m/s");
    }
  }
  report.azimuth_sigma_rad = measured.batch.ego_velocity.azimuth_sigma_rad;
  report.elevation_sigma_rad = measured.batch.ego_velocity.elevation_sigma_rad;
  report = CalibrateWithNoise(radar_frames, camera_poses, measured, std::move(report));
  report.total_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

}  // namespace radcal::calib
