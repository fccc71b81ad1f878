#include "radcal/calib/calibration_json.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

#include "../support/temp_folder.hpp"
#include "radcal/geometry/so3.hpp"

namespace radcal::calib {
namespace {

using nlohmann::json;
using radcal::testing::TempFolder;

geometry::SE3<double> SomeExtrinsic() {
  geometry::SE3<double> T_cr;
  T_cr.R = geometry::ExpSO3<double>(Eigen::Vector3d(1.2, -0.4, 0.25));
  T_cr.t = Eigen::Vector3d(0.071, -0.0125, 0.3);
  return T_cr;
}

std::filesystem::path WriteJson(const TempFolder& folder, const json& document) {
  const auto path = folder.path() / "extrinsic.json";
  std::ofstream(path) << document.dump(2);
  return path;
}

TEST(ExtrinsicJson, GivesEveryFormOfTheRotation) {
  const geometry::SE3<double> T_cr = SomeExtrinsic();
  const json extrinsic = ExtrinsicJson(T_cr);
  ASSERT_EQ(extrinsic["rotation_matrix"].size(), 3u);
  EXPECT_EQ(extrinsic["rotation_matrix"][1][2].get<double>(), T_cr.R(1, 2));
  const Eigen::Vector3d rotation_vector_deg(extrinsic["rotation_vector_deg"][0].get<double>(),
                                            extrinsic["rotation_vector_deg"][1].get<double>(),
                                            extrinsic["rotation_vector_deg"][2].get<double>());
  EXPECT_LT(
      (rotation_vector_deg * std::numbers::pi / 180.0 - Eigen::Vector3d(1.2, -0.4, 0.25)).norm(),
      1e-12);
  EXPECT_GE(extrinsic["quaternion_wxyz"][0].get<double>(), 0.0);
  EXPECT_EQ(extrinsic["translation_m"], json::array({0.071, -0.0125, 0.3}));
}

TEST(ReadExtrinsicFile, ReadsBackWhatExtrinsicJsonWrote) {
  TempFolder folder;
  const geometry::SE3<double> T_cr = SomeExtrinsic();
  const auto path =
      WriteJson(folder, {{"T_cam_radar", ExtrinsicJson(T_cr)},
                         {"time_offset_s", -0.0125},
                         {"scale", 0.75},
                         {"prior_sigma", {{"rotation_deg", 5}, {"translation_m", 0.02}}}});
  const Result<ExtrinsicFile> file = ReadExtrinsicFile(path);
  ASSERT_TRUE(file.ok()) << file.error().ToString();
  EXPECT_EQ(file->T_cr.R, T_cr.R);
  EXPECT_EQ(file->T_cr.t, T_cr.t);
  EXPECT_EQ(file->time_offset_s, -0.0125);
  EXPECT_EQ(file->scale, 0.75);
  EXPECT_EQ(file->prior_rotation_sigma_deg, 5.0);
  EXPECT_EQ(file->prior_translation_sigma_m, 0.02);
}

TEST(ExtrinsicFromJson, ReadsAnObjectInsideAnyDocumentAndNamesWhereItFailed) {
  const geometry::SE3<double> T_cr = SomeExtrinsic();
  const Result<geometry::SE3<double>> read = ExtrinsicFromJson(ExtrinsicJson(T_cr), "truth.json");
  ASSERT_TRUE(read.ok()) << read.error().ToString();
  EXPECT_EQ(read->R, T_cr.R);
  EXPECT_EQ(read->t, T_cr.t);

  json no_translation = ExtrinsicJson(T_cr);
  no_translation.erase("translation_m");
  const Result<geometry::SE3<double>> missing =
      ExtrinsicFromJson(no_translation, "truth.json: knock");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().message.rfind("truth.json: knock: T_cam_radar.translation_m", 0), 0u)
      << missing.error().message;
  EXPECT_FALSE(ExtrinsicFromJson(json::array({1, 2, 3}), "x").ok());
}

TEST(ReadExtrinsicFile, TakesTheQuaternionAloneAndLeavesMissingNumbersEmpty) {
  TempFolder folder;
  const geometry::SE3<double> T_cr = SomeExtrinsic();
  json extrinsic = ExtrinsicJson(T_cr);
  extrinsic.erase("rotation_matrix");
  const Result<ExtrinsicFile> file =
      ReadExtrinsicFile(WriteJson(folder, {{"T_cam_radar", extrinsic}}));
  ASSERT_TRUE(file.ok()) << file.error().ToString();
  EXPECT_LT((file->T_cr.R - T_cr.R).norm(), 1e-12);
  EXPECT_FALSE(file->time_offset_s.has_value());
  EXPECT_FALSE(file->scale.has_value());
  EXPECT_FALSE(file->prior_rotation_sigma_deg.has_value());
}

TEST(ReadExtrinsicFile, RefusesWhatIsNoExtrinsic) {
  TempFolder folder;
  const json good = ExtrinsicJson(SomeExtrinsic());
  json not_rotation = good;
  not_rotation["rotation_matrix"][0][0] = 2.0;
  json disagreeing = good;
  disagreeing["quaternion_wxyz"] = json::array({1, 0, 0, 0});
  json no_rotation = good;
  no_rotation.erase("rotation_matrix");
  no_rotation.erase("quaternion_wxyz");
  json short_translation = good;
  short_translation["translation_m"] = json::array({1, 2});
  const std::vector<std::pair<json, std::string>> cases = {
      {json::array({1}), "not a JSON object"},
      {{{"T_cam_radar", nullptr}, {"status", "degenerate"}}, "no T_cam_radar object"},
      {{{"T_cam_radar", not_rotation}}, "T_cam_radar.rotation_matrix is not a rotation"},
      {{{"T_cam_radar", disagreeing}}, "T_cam_radar.rotation_matrix and quaternion_wxyz disagree"},
      {{{"T_cam_radar", no_rotation}}, "T_cam_radar needs rotation_matrix or quaternion_wxyz"},
      {{{"T_cam_radar", short_translation}}, "T_cam_radar.translation_m must be 3 numbers"},
      {{{"T_cam_radar", good}, {"scale", -1.0}}, "scale must be > 0"},
      {{{"T_cam_radar", good}, {"prior_sigma", {{"rotation_deg", 0}}}},
       "prior_sigma values must be > 0"},
  };
  for (const auto& [document, what] : cases) {
    const auto path = WriteJson(folder, document);
    const Result<ExtrinsicFile> file = ReadExtrinsicFile(path);
    ASSERT_FALSE(file.ok()) << what;
    EXPECT_EQ(file.error().code, ErrorCode::kInvalidArgument);
    EXPECT_EQ(file.error().message.rfind(path.string() + ": " + what, 0), 0u)
        << file.error().message;
  }
  const Result<ExtrinsicFile> missing = ReadExtrinsicFile(folder.path() / "none.json");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().code, ErrorCode::kNotFound);
}

TEST(CalibrationResultJson, OkGivesTheAnswerAndItReadsBackAsAnExtrinsic) {
  CalibrationReport report;
  CalibrationResult& r = report.result;
  r.status = CalibrationStatus::kOk;
  r.parameters.T_cr = SomeExtrinsic();
  r.parameters.time_offset_s = 0.0215;
  r.parameters.scale = 1.25;
  r.parameters.segment_scales = {{0, 1.25}};
  r.parameter_names = {"rot_x", "rot_y", "rot_z", "t_x", "t_y", "t_z", "tau", "scale"};
  r.covariance = Eigen::MatrixXd::Identity(8, 8) * 1e-6;
  r.stddev = Eigen::VectorXd::Constant(8, 1e-3);
  r.has_covariance = true;
  const CalibrationOptions options;
  const json out =
      CalibrationResultJson(report, options, {"radar.csv", "csv", "poses.tum", "tum", 10.0, 70.0});
  EXPECT_EQ(out["format"], "radcal.calibration");
  EXPECT_EQ(out["format_version"], 1);
  EXPECT_EQ(out["status"], "ok");
  EXPECT_EQ(out["time_offset_s"], 0.0215);
  EXPECT_EQ(out["scale"], 1.25);
  EXPECT_NEAR(out["stddev"]["rotation_deg"][0].get<double>(), 1e-3 * 180.0 / std::numbers::pi,
              1e-15);
  EXPECT_EQ(out["stddev"]["scale"], 1e-3);
  EXPECT_EQ(out["covariance"]["matrix"].size(), 8u);
  EXPECT_EQ(out["segment_scales"][0]["scale"], 1.25);
  EXPECT_FALSE(out.contains("unreliable_estimate"));
  EXPECT_EQ(out["inputs"]["window_end_s"], 70.0);

  TempFolder folder;
  const Result<ExtrinsicFile> file = ReadExtrinsicFile(WriteJson(folder, out));
  ASSERT_TRUE(file.ok()) << file.error().ToString();
  EXPECT_EQ(file->T_cr.R, r.parameters.T_cr.R);
  EXPECT_EQ(file->time_offset_s, 0.0215);
}

TEST(CalibrationResultJson, DegenerateAndFailedGiveNoAnswer) {
  CalibrationReport report;
  report.result.parameters.T_cr = SomeExtrinsic();
  report.result.parameters.time_offset_s = 0.01;
  report.result.status = CalibrationStatus::kDegenerate;
  report.result.message = "translation along camera y is not excited";
  const CalibrationOptions options;
  const json degenerate = CalibrationResultJson(report, options, {});
  EXPECT_EQ(degenerate["status"], "degenerate");
  EXPECT_EQ(degenerate["message"], "translation along camera y is not excited");
  EXPECT_TRUE(degenerate["T_cam_radar"].is_null());
  EXPECT_TRUE(degenerate["time_offset_s"].is_null());
  EXPECT_TRUE(degenerate["stddev"].is_null());
  EXPECT_TRUE(degenerate["segment_scales"].is_null());
  EXPECT_EQ(degenerate["unreliable_estimate"]["time_offset_s"], 0.01);

  report.result.status = CalibrationStatus::kFailed;
  const json failed = CalibrationResultJson(report, options, {});
  EXPECT_EQ(failed["status"], "failed");
  EXPECT_TRUE(failed["T_cam_radar"].is_null());
  EXPECT_FALSE(failed.contains("unreliable_estimate"));
}

}  // namespace
}  // namespace radcal::calib
