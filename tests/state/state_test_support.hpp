// Test helpers of the state suite: whole-file reads and writes, and result.json-like objects.
#pragma once

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "../support/temp_folder.hpp"
#include "../support/whole_files.hpp"

namespace radcal::state::testing {

using radcal::testing::ReadWholeFile;
using radcal::testing::TempFolder;
using radcal::testing::WriteWholeFile;

/// An object shaped like result.json, with numbers that only an exact writer keeps.
inline nlohmann::json CalibrationObject(double tau_s) {
  nlohmann::json object = nlohmann::json::parse(R"({
    "format": "radcal.calibration", "format_version": 1, "status": "ok",
    "message": "time offset near the edge \u00e9",
    "T_cam_radar": {"rotation_matrix": [[1, 0, 0], [0, 0, -1], [0, 1, 0]],
                    "quaternion_wxyz": [0.7071067811865476, 0.7071067811865475, 0, 0],
                    "translation_m": [0.1, -0.020000000000000004, 1e-300]},
    "scale": 1.0000000000000002, "scale_estimated": true,
    "covariance": {"parameters": ["rot_x", "tau"], "matrix": [[2.5e-7, -1e-9], [-1e-9, 4e-8]]},
    "held_at_prior": [], "segment_scales": null})");
  object["time_offset_s"] = tau_s;
  return object;
}

}  // namespace radcal::state::testing
