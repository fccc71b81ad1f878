#include "radcal/calib/calibration_json.hpp"

#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <vector>

#include "radcal/geometry/quaternion.hpp"
#include "radcal/geometry/rotation_matrix_check.hpp"
#include "radcal/geometry/so3.hpp"

namespace radcal::calib {
namespace {

using nlohmann::json;

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

json Vector(const Eigen::VectorXd& v) {
  json out = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) out.push_back(v[i]);
  return out;
}

json Matrix(const Eigen::MatrixXd& m) {
  json rows = json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) rows.push_back(Vector(m.row(i).transpose()));
  return rows;
}

Error Invalid(const std::filesystem::path& path, const std::string& what) {
  return Error{ErrorCode::kInvalidArgument, path.string() + ": " + what};
}

// A JSON array of `n` finite numbers.
std::optional<Eigen::VectorXd> Numbers(const json& value, std::size_t n) {
  if (!value.is_array() || value.size() != n) return std::nullopt;
  Eigen::VectorXd out(static_cast<Eigen::Index>(n));
  for (std::size_t i = 0; i < n; ++i) {
    if (!value[i].is_number()) return std::nullopt;
    out[static_cast<Eigen::Index>(i)] = value[i].get<double>();
    if (!std::isfinite(out[static_cast<Eigen::Index>(i)])) return std::nullopt;
  }
  return out;
}

Result<Eigen::Matrix3d> RotationOf(const json& extrinsic, const std::filesystem::path& path) {
  std::optional<Eigen::Matrix3d> from_matrix;
  if (extrinsic.contains("rotation_matrix")) {
    const json& rows = extrinsic["rotation_matrix"];
    if (!rows.is_array() || rows.size() != 3) {
      return Invalid(path, "T_cam_radar.rotation_matrix must be 3 rows of 3 numbers");
    }
    Eigen::Matrix3d R;
    for (std::size_t i = 0; i < 3; ++i) {
      const auto row = Numbers(rows[i], 3);
      if (!row) return Invalid(path, "T_cam_radar.rotation_matrix must be 3 rows of 3 numbers");
      R.row(static_cast<Eigen::Index>(i)) = row->transpose();
    }
    if (!geometry::IsRotationMatrix(R)) {
      return Invalid(path, "T_cam_radar.rotation_matrix is not a rotation (R^T R != I or det < 0)");
    }
    from_matrix = R;
  }
  std::optional<Eigen::Matrix3d> from_quaternion;
  if (extrinsic.contains("quaternion_wxyz")) {
    const auto wxyz = Numbers(extrinsic["quaternion_wxyz"], 4);
    if (!wxyz || wxyz->norm() < 1e-6) {
      return Invalid(path, "T_cam_radar.quaternion_wxyz must be 4 numbers, not all zero");
    }
    const Eigen::Vector4d q = *wxyz / wxyz->norm();
    from_quaternion = geometry::RotationMatrixFromQuaternion<double>(geometry::FromWxyz<double>(q));
  }
  if (from_matrix && from_quaternion &&
      geometry::LogSO3<double>(*from_matrix * from_quaternion->transpose()).norm() > 1e-5) {
    return Invalid(path, "T_cam_radar.rotation_matrix and quaternion_wxyz disagree");
  }
  if (from_matrix) return *from_matrix;
  if (from_quaternion) return *from_quaternion;
  return Invalid(path, "T_cam_radar needs rotation_matrix or quaternion_wxyz");
}

std::optional<double> OptionalNumber(const json& object, const char* key) {
  if (!object.contains(key) || !object[key].is_number()) return std::nullopt;
  const double value = object[key].get<double>();
  return std::isfinite(value) ? std::optional<double>(value) : std::nullopt;
}

json ParametersJson(const CalibrationParameters& p) {
  return {{"T_cam_radar", ExtrinsicJson(p.T_cr)},
          {"time_offset_s", p.time_offset_s},
          {"scale", p.scale}};
}

// Standard deviations in user units: rotation about the camera axes in degrees (left
// perturbation), translation in metres, tau in seconds, scale (absolute).
json StddevJson(const CalibrationResult& r) {
  const Eigen::VectorXd& s = r.stddev;
  json out = {{"rotation_deg", Vector(kRadToDeg * s.head<3>())},
              {"translation_m", Vector(s.segment<3>(3))},
              {"time_offset_s", s[6]}};
  out["scale"] = s.size() > 7 ? json(s[7]) : json(nullptr);
  return out;
}

json ClosedFormJson(const ClosedFormResult& cf) {
  return {{"status", ToString(cf.status)},
          {"T_cam_radar", ExtrinsicJson(geometry::SE3<double>{cf.R_cr, cf.t_cr_m})},
          {"time_offset_s", cf.time_offset_s},
          {"scale", cf.scale},
          {"time_offset_at_window_edge", cf.time_offset_at_window_edge},
          {"frames_used", cf.frames_used},
          {"frames_rejected", cf.frames_rejected},
          {"rms_residual_mps", cf.rms_residual_mps},
          {"degeneracy", cf.degeneracy.description}};
}

}  // namespace

json ExtrinsicJson(const geometry::SE3<double>& T_cr) {
  const Eigen::Vector4d q =
      geometry::ToWxyz<double>(geometry::QuaternionFromRotationMatrix<double>(T_cr.R));
  return {{"rotation_matrix", Matrix(T_cr.R)},
          {"quaternion_wxyz", Vector(q)},
          {"rotation_vector_deg", Vector(kRadToDeg * geometry::LogSO3<double>(T_cr.R))},
          {"translation_m", Vector(T_cr.t)}};
}

Result<geometry::SE3<double>> ExtrinsicFromJson(const json& extrinsic, const std::string& where) {
  if (!extrinsic.is_object()) return Invalid(where, "T_cam_radar must be an object");
  geometry::SE3<double> T_cr;
  Result<Eigen::Matrix3d> R = RotationOf(extrinsic, where);
  if (!R.ok()) return R.error();
  T_cr.R = *R;
  const auto t =
      extrinsic.contains("translation_m") ? Numbers(extrinsic["translation_m"], 3) : std::nullopt;
  if (!t) return Invalid(where, "T_cam_radar.translation_m must be 3 numbers");
  T_cr.t = *t;
  return T_cr;
}

Result<ExtrinsicFile> ReadExtrinsicFile(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) return Error{ErrorCode::kNotFound, path.string() + ": cannot open"};
  std::stringstream text;
  text << in.rdbuf();
  const json document = json::parse(text.str(), nullptr, /*allow_exceptions=*/false);
  if (document.is_discarded() || !document.is_object()) {
    return Invalid(path, "not a JSON object");
  }
  if (!document.contains("T_cam_radar") || !document["T_cam_radar"].is_object()) {
    return Invalid(path,
                   "no T_cam_radar object (a result.json of a degenerate or failed "
                   "calibration has none)");
  }
  ExtrinsicFile file;
  Result<geometry::SE3<double>> T_cr = ExtrinsicFromJson(document["T_cam_radar"], path.string());
  if (!T_cr.ok()) return T_cr.error();
  file.T_cr = *T_cr;
  file.time_offset_s = OptionalNumber(document, "time_offset_s");
  file.scale = OptionalNumber(document, "scale");
  if (file.scale && !(*file.scale > 0.0)) return Invalid(path, "scale must be > 0");
  if (document.contains("prior_sigma") && document["prior_sigma"].is_object()) {
    const json& sigma = document["prior_sigma"];
    file.prior_rotation_sigma_deg = OptionalNumber(sigma, "rotation_deg");
    file.prior_translation_sigma_m = OptionalNumber(sigma, "translation_m");
    if ((file.prior_rotation_sigma_deg && !(*file.prior_rotation_sigma_deg > 0.0)) ||
        (file.prior_translation_sigma_m && !(*file.prior_translation_sigma_m > 0.0))) {
      return Invalid(path, "prior_sigma values must be > 0");
    }
  }
  return file;
}

json CalibrationResultJson(const CalibrationReport& report, const CalibrationOptions& options,
                           const CalibrationInputs& inputs) {
  const CalibrationResult& r = report.result;
  json out;
  out["format"] = "radcal.calibration";
  out["format_version"] = 1;
  out["status"] = ToString(r.status);
  out["message"] = r.message;
  out["conventions"] =
      "T_cam_radar maps radar-frame points into the camera frame (p_c = R p_r + t); a radar "
      "measurement stamped t happened at camera-clock time t + time_offset_s; metric length = "
      "scale x camera length; rotation uncertainty is about the camera axes (left perturbation)";

  const bool ok = r.status == CalibrationStatus::kOk;
  const bool degenerate = r.status == CalibrationStatus::kDegenerate;
  out["T_cam_radar"] = ok ? ExtrinsicJson(r.parameters.T_cr) : json(nullptr);
  out["time_offset_s"] = ok ? json(r.parameters.time_offset_s) : json(nullptr);
  out["scale"] = ok ? json(r.parameters.scale) : json(nullptr);
  out["scale_estimated"] = !options.batch.metric;
  out["stddev"] = ok && r.has_covariance ? StddevJson(r) : json(nullptr);
  if (ok && r.has_covariance) {
    out["covariance"] = {{"parameters", r.parameter_names},
                         {"units", "rad (rot_*), m (t_*), s (tau), 1 (scale)"},
                         {"matrix", Matrix(r.covariance)}};
  } else {
    out["covariance"] = nullptr;
  }
  if (degenerate) out["unreliable_estimate"] = ParametersJson(r.parameters);
  out["held_at_prior"] = r.held_at_prior;
  // One scale per camera segment (visual odometry restarts): `scale` above is the first one.
  json segments = json::array();
  if (ok) {
    for (std::size_t i = 0; i < r.parameters.segment_scales.size(); ++i) {
      const SegmentScale& segment = r.parameters.segment_scales[i];
      const Eigen::Index index = 7 + static_cast<Eigen::Index>(i);
      const bool has_stddev = !options.batch.metric && r.has_covariance && index < r.stddev.size();
      segments.push_back({{"segment", segment.segment},
                          {"scale", segment.scale},
                          {"stddev", has_stddev ? json(r.stddev[index]) : json(nullptr)}});
    }
  }
  out["segment_scales"] = ok ? segments : json(nullptr);

  const Identifiability& id = r.identifiability;
  out["identifiability"] = {{"identifiable", id.identifiable},
                            {"parameters", id.parameter_names},
                            {"singular_values", Vector(id.singular_values)},
                            {"smallest_singular_value", id.smallest_singular_value},
                            {"threshold", options.batch.identifiability.min_normalized_information},
                            {"weakest_direction", Vector(id.weakest_direction)},
                            {"description", id.description}};
  out["residuals"] = {
      {"radar_whitened_rms", r.residuals.radar_whitened_rms},
      {"radar_rms_mps", r.residuals.radar_rms_mps},
      {"radar_detections_beyond_3_sigma", r.residuals.radar_detections_beyond_3_sigma},
      {"camera_rotation_rms_rad", r.residuals.camera_rotation_rms_rad},
      {"camera_position_rms", r.residuals.camera_position_rms}};
  out["counts"] = {{"radar_frames_total", r.counts.radar_frames_total},
                   {"radar_frames_used", r.counts.radar_frames_used},
                   {"radar_frames_rejected", r.counts.radar_frames_rejected},
                   {"radar_frames_in_camera_gaps", r.counts.radar_frames_in_camera_gaps},
                   {"detections_used", r.counts.detections_used},
                   {"detections_rejected", r.counts.detections_rejected},
                   {"detections_off_static_scene", r.counts.detections_off_static_scene},
                   {"camera_poses_used", r.counts.camera_poses_used},
                   {"camera_poses_rejected", r.counts.camera_poses_rejected}};
  out["solver"] = {{"termination", r.solver.termination},
                   {"iterations", r.solver.iterations},
                   {"initial_cost", r.solver.initial_cost},
                   {"final_cost", r.solver.final_cost},
                   {"total_time_s", r.solver.total_time_s}};
  json initialisation = {{"source", ToString(report.initial_guess_source)}};
  if (report.closed_form) {
    initialisation["closed_form"] = ClosedFormJson(*report.closed_form);
  } else {
    initialisation["closed_form"] = nullptr;
    initialisation["closed_form_error"] = report.closed_form_error;
  }
  out["initialisation"] = initialisation;
  json radar_noise = {
      {"doppler_sigma_mps", report.doppler_sigma_mps},
      {"measured", report.doppler_noise.has_value()},
      {"azimuth_sigma_deg", report.azimuth_sigma_rad * 180.0 / std::numbers::pi},
      {"elevation_sigma_deg", report.elevation_sigma_rad * 180.0 / std::numbers::pi}};
  if (report.doppler_noise) {
    const radar::DopplerNoiseEstimate& noise = *report.doppler_noise;
    radar_noise["frames_used"] = noise.frames_used;
    radar_noise["residuals_used"] = noise.residuals_used;
    radar_noise["doppler_only_sigma_mps"] = noise.doppler_only_sigma_mps;
    const auto degrees = [](const std::optional<double>& rad) {
      return rad ? json(*rad * 180.0 / std::numbers::pi) : json(nullptr);
    };
    radar_noise["azimuth_sigma_deg_measured"] = degrees(noise.azimuth_sigma_rad);
    radar_noise["elevation_sigma_deg_measured"] = degrees(noise.elevation_sigma_rad);
  } else if (!report.doppler_noise_error.empty()) {
    radar_noise["error"] = report.doppler_noise_error;
  }
  out["radar_noise"] = radar_noise;
  out["static_scene"] = {{"enabled", options.static_scene.enabled},
                         {"message", report.static_scene_message}};
  out["settings"] = {{"radar_residual", ToString(options.batch.radar_residual)},
                     {"knot_spacing_s", ToSeconds(options.batch.knot_spacing)},
                     {"time_offset_window_s", options.batch.time_offset_window_s},
                     {"prior", options.batch.prior.has_value()}};
  out["inputs"] = {{"radar", inputs.radar_path},
                   {"radar_format", inputs.radar_format},
                   {"camera_poses", inputs.camera_path},
                   {"camera_format", inputs.camera_format},
                   {"window_begin_s", inputs.window_begin_s},
                   {"window_end_s", inputs.window_end_s}};
  return out;
}

}  // namespace radcal::calib
