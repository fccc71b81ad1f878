// The JSON files of a calibration: result.json written by `radcal calibrate`, and the extrinsic
// files it reads (--prior, --initial-guess, --reference).
//
// A library of its own (radcal_calib_json) so that the tool and the daemon write the same objects:
// the daemon's state files and history carry result.json objects, and anything either writes can
// be handed back to the other.
//
// One object shape carries an extrinsic everywhere, so that any result.json, and the truth.json
// of `radcal simulate`, can be handed back as a prior, a start or a reference:
//   "T_cam_radar": { "rotation_matrix": [[r00, r01, r02], [...], [...]],   (row-major R_cr)
//                    "quaternion_wxyz": [w, x, y, z],
//                    "translation_m":   [x, y, z] }                         (t_cr, metres)
//   "time_offset_s": tau,  "scale": s
// T_cam_radar maps radar-frame points into the camera frame (p_c = R_cr p_r + t_cr); a radar
// measurement stamped t happened at camera-clock time t + tau; metric length = s x camera length.
// The full result.json schema is in docs/formats.md.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "radcal/calib/calibration_parameters.hpp"
#include "radcal/calib/calibration_pipeline.hpp"
#include "radcal/core/result.hpp"
#include "radcal/geometry/se3.hpp"

namespace radcal::calib {

/// The "T_cam_radar" object of an extrinsic.
nlohmann::json ExtrinsicJson(const geometry::SE3<double>& T_cr);

/// The extrinsic of a "T_cam_radar" object (the rules of ReadExtrinsicFile); `where` begins every
/// error message (a file name, "truth.json: knock").
Result<geometry::SE3<double>> ExtrinsicFromJson(const nlohmann::json& T_cam_radar,
                                                const std::string& where);

/// An extrinsic read back: T_cam_radar always, time offset and scale when the file has them.
struct ExtrinsicFile {
  geometry::SE3<double> T_cr;
  std::optional<double> time_offset_s;
  std::optional<double> scale;
  /// "prior_sigma": {"rotation_deg": .., "translation_m": ..} when present.
  std::optional<double> prior_rotation_sigma_deg;
  std::optional<double> prior_translation_sigma_m;
};

/// Reads the extrinsic of `path`. T_cam_radar may give the rotation as rotation_matrix (checked to
/// be a rotation to 1e-6) or quaternion_wxyz (normalised); when it gives both they must agree.
Result<ExtrinsicFile> ReadExtrinsicFile(const std::filesystem::path& path);

/// What a calibration used, recorded in result.json beside the answer.
struct CalibrationInputs {
  std::string radar_path;
  std::string radar_format;
  std::string camera_path;
  std::string camera_format;
  double window_begin_s = 0.0;  // camera-clock seconds (Unix epoch for real logs)
  double window_end_s = 0.0;
};

/// result.json. For status ok the answer is in T_cam_radar / time_offset_s / scale; for degenerate
/// those are null and the best numbers go to "unreliable_estimate", so that nothing reading only
/// the main fields can take a degenerate window for an answer; for failed there are no numbers.
nlohmann::json CalibrationResultJson(const CalibrationReport& report,
                                     const CalibrationOptions& options,
                                     const CalibrationInputs& inputs);

}  // namespace radcal::calib
