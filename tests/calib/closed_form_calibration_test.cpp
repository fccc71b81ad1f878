#include "radcal/calib/closed_form_calibration.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "radcal/core/stamped_pose.hpp"
#include "radcal/geometry/so3.hpp"
#include "radcal/radar/ego_velocity_estimator.hpp"
#include "radcal/sim/scenario.hpp"

namespace radcal::calib {
namespace {

using sim::MountingKind;
using sim::Scenario;
using sim::ScenarioOptions;
using sim::TrajectoryProfile;

// The simulator's radar frames through the real ego-velocity estimator, as a calibration gets them.
std::vector<ClosedFormRadarSample> EgoVelocities(const Scenario& scenario) {
  radar::EgoVelocityEstimator estimator{radar::EgoVelocityOptions{}};
  std::vector<ClosedFormRadarSample> samples;
  radar::EgoVelocityResult ego;
  for (const RadarFrame& frame : scenario.radar_frames) {
    estimator.Estimate(frame, &ego);
    if (!radar::HasEstimate(ego.status) || ego.planar) continue;
    samples.push_back({frame.stamp, ego.v_r_mps, ego.covariance_v_r});
  }
  return samples;
}

struct Errors {
  double rotation_deg = 0.0;
  double translation_m = 0.0;
  double time_offset_s = 0.0;
  double relative_scale = 0.0;
};

Errors ErrorsOf(const ClosedFormResult& result, const Scenario& scenario) {
  Errors e;
  e.rotation_deg = geometry::AngularDistanceDeg<double>(result.R_cr, scenario.truth.T_cr.R);
  e.translation_m = (result.t_cr_m - scenario.truth.T_cr.t).norm();
  e.time_offset_s = std::abs(result.time_offset_s - ToSeconds(scenario.truth.time_offset));
  e.relative_scale = std::abs(result.scale / scenario.truth.scale - 1.0);
  return e;
}

void Print(const char* name, const Errors& e, const ClosedFormResult& r) {
  std::printf(
      "[%s] rot %.3f deg  trans %.2f cm  tau %.3f ms  scale %.3f %%  status %s  used %zu "
      "rejected %zu usable %zu  rms %.4f m/s  chi2/dof %.2f  weakest sigma %.3g (%s)\n",
      name, e.rotation_deg, 100.0 * e.translation_m, 1e3 * e.time_offset_s,
      100.0 * e.relative_scale, ToString(r.status), r.frames_used, r.frames_rejected,
      r.frames_usable, r.rms_residual_mps, r.chi2_per_dof, r.degeneracy.normalized_sigmas(0),
      r.degeneracy.description.c_str());
}

struct Case {
  const char* name;
  TrajectoryProfile profile;
  MountingKind mounting;
  std::uint64_t seed;
};

ScenarioOptions OptionsFor(const Case& c) {
  ScenarioOptions options = ScenarioOptions::ForProfile(c.profile, c.seed);
  options.metric = false;
  options.mounting.kind = c.mounting;
  options.max_abs_time_offset_s = 0.1;
  return options;
}

Result<ClosedFormResult> Solve(const Scenario& scenario, const ClosedFormOptions& options = {}) {
  Result<CameraVelocity> camera = CameraVelocity::Fit(scenario.camera_poses);
  EXPECT_TRUE(camera.ok()) << camera.error().ToString();
  return SolveClosedForm(*camera, EgoVelocities(scenario), options);
}

class ClosedFormAccuracyTest : public ::testing::TestWithParam<Case> {};

TEST_P(ClosedFormAccuracyTest, RecoversExtrinsicTimeOffsetAndScale) {
  const Case c = GetParam();
  const Scenario scenario = sim::GenerateScenario(OptionsFor(c));
  const Result<ClosedFormResult> result = Solve(scenario);
  ASSERT_TRUE(result.ok()) << result.error().ToString();
  const Errors e = ErrorsOf(*result, scenario);
  Print(c.name, e, *result);
  EXPECT_EQ(result->status, ClosedFormStatus::kOk) << result->degeneracy.description;
  EXPECT_LT(e.rotation_deg, 2.0);
  EXPECT_LT(e.translation_m, 0.03);
  EXPECT_LT(e.time_offset_s, 0.003);
  EXPECT_LT(e.relative_scale, 0.02);
}

INSTANTIATE_TEST_SUITE_P(
    Scenarios, ClosedFormAccuracyTest,
    ::testing::Values(
        Case{"handheld_perturbed", TrajectoryProfile::kHandheld, MountingKind::kPerturbed, 1},
        Case{"handheld_backward", TrajectoryProfile::kHandheld, MountingKind::kBackward, 2},
        Case{"handheld_arbitrary", TrajectoryProfile::kHandheld, MountingKind::kArbitrary, 3},
        Case{"agile_perturbed", TrajectoryProfile::kAgile, MountingKind::kPerturbed, 4},
        Case{"agile_backward", TrajectoryProfile::kAgile, MountingKind::kBackward, 5},
        Case{"agile_arbitrary", TrajectoryProfile::kAgile, MountingKind::kArbitrary, 6}),
    [](const ::testing::TestParamInfo<Case>& param_info) {
      return std::string(param_info.param.name);
    });

// Metric egomotion with s fixed: the scale is exactly 1 and the rest as accurate as above.
TEST(ClosedFormTest, MetricModeFixesTheScale) {
  ScenarioOptions options =
      OptionsFor({"metric", TrajectoryProfile::kHandheld, MountingKind::kArbitrary, 21});
  options.metric = true;
  const Scenario scenario = sim::GenerateScenario(options);
  ClosedFormOptions closed_form;
  closed_form.metric = true;
  const Result<ClosedFormResult> result = Solve(scenario, closed_form);
  ASSERT_TRUE(result.ok()) << result.error().ToString();
  const Errors e = ErrorsOf(*result, scenario);
  Print("metric", e, *result);
  EXPECT_EQ(result->scale, 1.0);
  EXPECT_EQ(result->degeneracy.num_parameters, 7);
  EXPECT_EQ(result->status, ClosedFormStatus::kOk);
  EXPECT_LT(e.rotation_deg, 2.0);
  EXPECT_LT(e.translation_m, 0.03);
  EXPECT_LT(e.time_offset_s, 0.003);
}

// The cost curve covers the window and its smallest value lies at the true offset (within the
// grid step); the refined tau is far closer.
TEST(ClosedFormTest, CostCurveHasItsMinimumAtTheTrueOffset) {
  ScenarioOptions options =
      OptionsFor({"curve", TrajectoryProfile::kHandheld, MountingKind::kPerturbed, 22});
  options.time_offset_s = -0.137;
  const Scenario scenario = sim::GenerateScenario(options);
  const Result<ClosedFormResult> result = Solve(scenario);
  ASSERT_TRUE(result.ok()) << result.error().ToString();
  const std::vector<ClosedFormCostSample>& curve = result->cost_curve;
  ASSERT_GE(curve.size(), 51u);
  EXPECT_DOUBLE_EQ(curve.front().time_offset_s, -0.25);
  EXPECT_DOUBLE_EQ(curve.back().time_offset_s, 0.25);
  const auto best = std::min_element(
      curve.begin(), curve.end(),
      [](const ClosedFormCostSample& a, const ClosedFormCostSample& b) { return a.cost < b.cost; });
  EXPECT_NEAR(best->time_offset_s, -0.137, 0.01);
  EXPECT_NEAR(result->time_offset_s, -0.137, 0.003);
  // Far from the minimum the cost is much larger: tau is well determined by the window.
  EXPECT_GT(curve.front().cost, 10.0 * best->cost);
  EXPECT_FALSE(result->time_offset_at_window_edge);
}

// A true offset outside the window puts the minimum on its edge: flagged, and the status says so.
TEST(ClosedFormTest, OffsetOutsideTheWindowIsFlagged) {
  ScenarioOptions options =
      OptionsFor({"edge", TrajectoryProfile::kHandheld, MountingKind::kPerturbed, 23});
  options.time_offset_s = 0.32;
  const Scenario scenario = sim::GenerateScenario(options);
  const Result<ClosedFormResult> result = Solve(scenario);
  ASSERT_TRUE(result.ok()) << result.error().ToString();
  std::printf("[edge] tau %.4f s\n", result->time_offset_s);
  EXPECT_TRUE(result->time_offset_at_window_edge);
  EXPECT_EQ(result->status, ClosedFormStatus::kTimeOffsetAtEdge);
  EXPECT_GT(result->time_offset_s, 0.24);
  EXPECT_LE(result->time_offset_s, 0.25);

  // Inside the window but within one grid step of its edge: found, and still flagged.
  options.time_offset_s = 0.245;
  const Scenario near_edge = sim::GenerateScenario(options);
  const Result<ClosedFormResult> near = Solve(near_edge);
  ASSERT_TRUE(near.ok()) << near.error().ToString();
  EXPECT_NEAR(near->time_offset_s, 0.245, 0.003);
  EXPECT_TRUE(near->time_offset_at_window_edge);
}

// 20 % outlier detections per frame (moving objects, multipath) plus 10 % of the ego-velocities
// replaced by garbage (a truck filling the view): the garbage frames are rejected and the
// estimate keeps the accuracy of the clean case.
TEST(ClosedFormTest, OutliersDoNotBreakIt) {
  ScenarioOptions options =
      OptionsFor({"outliers", TrajectoryProfile::kHandheld, MountingKind::kBackward, 24});
  options.radar.outlier_fraction = 0.2;
  const Scenario scenario = sim::GenerateScenario(options);
  std::vector<ClosedFormRadarSample> samples = EgoVelocities(scenario);
  std::size_t corrupted = 0;
  for (std::size_t i = 0; i < samples.size(); i += 10) {
    // A velocity of the right size in a wrong direction: 1.5 m/s along a rotating axis.
    const double a = 0.7 * static_cast<double>(i);
    samples[i].v_r_mps = 1.5 * Eigen::Vector3d(std::cos(a), std::sin(a), 0.3).normalized();
    ++corrupted;
  }
  const Result<CameraVelocity> camera = CameraVelocity::Fit(scenario.camera_poses);
  ASSERT_TRUE(camera.ok());
  const Result<ClosedFormResult> result = SolveClosedForm(*camera, samples);
  ASSERT_TRUE(result.ok()) << result.error().ToString();
  const Errors e = ErrorsOf(*result, scenario);
  Print("outliers", e, *result);
  EXPECT_EQ(result->status, ClosedFormStatus::kOk);
  EXPECT_LT(e.rotation_deg, 2.0);
  EXPECT_LT(e.translation_m, 0.03);
  EXPECT_LT(e.time_offset_s, 0.003);
  EXPECT_LT(e.relative_scale, 0.02);
  // Nearly every corrupted frame is rejected (a few may fall close to the truth by chance).
  EXPECT_GE(result->frames_rejected, corrupted * 9 / 10);
}

// The planar figure-eight of a car rotates about one axis only (yaw, camera -y): translation
// along that axis is unobservable (omega x t_cr cannot see it, thesis eq. 5.58). The closed form
// still returns numbers but says degenerate and names that direction.
TEST(ClosedFormTest, VehicleIsReportedDegenerateAlongTheYawAxis) {
  ScenarioOptions options =
      OptionsFor({"vehicle", TrajectoryProfile::kVehicle, MountingKind::kPerturbed, 25});
  const Scenario scenario = sim::GenerateScenario(options);
  const Result<ClosedFormResult> result = Solve(scenario);
  ASSERT_TRUE(result.ok()) << result.error().ToString();
  const Errors e = ErrorsOf(*result, scenario);
  Print("vehicle", e, *result);
  EXPECT_EQ(result->status, ClosedFormStatus::kDegenerate);
  EXPECT_TRUE(result->degeneracy.degenerate);
  EXPECT_GT(result->degeneracy.normalized_sigmas(0), 1.0);
  EXPECT_EQ(result->degeneracy.weakest_parameter, ClosedFormParameter::kTranslation);
  // The rig's up axis is camera -y (SensorRig): the weak axis is within 10 deg of it.
  EXPECT_GT(std::abs(result->degeneracy.weakest_axis_c.y()),
            std::cos(10.0 * std::numbers::pi / 180.0));
  EXPECT_GT(result->degeneracy.translation_sigma_m.y(), 0.05);
  EXPECT_NE(result->degeneracy.description.find("translation"), std::string::npos);
  // The linear system loses a column of A as well (v_r spans a plane).
  std::printf("[vehicle] linear singular values %s\n",
              ::testing::PrintToString(result->degeneracy.linear_singular_values.transpose().eval())
                  .c_str());
  EXPECT_LT(result->degeneracy.linear_singular_values(0), 0.1);
}

TEST(ClosedFormTest, TooFewFramesIsAnErrorNotANumber) {
  ScenarioOptions options =
      OptionsFor({"few", TrajectoryProfile::kHandheld, MountingKind::kPerturbed, 26});
  options.duration_s = 10.0;
  const Scenario scenario = sim::GenerateScenario(options);
  const Result<CameraVelocity> camera = CameraVelocity::Fit(scenario.camera_poses);
  ASSERT_TRUE(camera.ok());
  std::vector<ClosedFormRadarSample> samples = EgoVelocities(scenario);
  ASSERT_GT(samples.size(), 100u);
  samples.resize(40);
  const Result<ClosedFormResult> few = SolveClosedForm(*camera, samples);
  ASSERT_FALSE(few.ok());
  EXPECT_EQ(few.error().code, ErrorCode::kFailedPrecondition);
  EXPECT_NE(few.error().message.find("at least 48"), std::string::npos) << few.error().message;

  const Result<ClosedFormResult> none = SolveClosedForm(*camera, {});
  EXPECT_FALSE(none.ok());

  // Frames outside the camera trajectory do not count.
  std::vector<ClosedFormRadarSample> late = EgoVelocities(scenario);
  for (ClosedFormRadarSample& sample : late) sample.stamp += std::chrono::seconds(60);
  const Result<ClosedFormResult> outside = SolveClosedForm(*camera, late);
  EXPECT_FALSE(outside.ok());

  ClosedFormOptions invalid;
  invalid.velocity_sigma_floor_mps = 0.0;
  const Result<ClosedFormResult> bad = SolveClosedForm(*camera, EgoVelocities(scenario), invalid);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().code, ErrorCode::kInvalidArgument);
}

// Poses given as T_cw instead of T_wc make the velocities inconsistent with any rigid mount; the
// closed form must not return a confident number for them.
TEST(ClosedFormTest, InvertedPosesAreNotReportedAsASuccess) {
  ScenarioOptions options =
      OptionsFor({"inverted", TrajectoryProfile::kHandheld, MountingKind::kPerturbed, 27});
  options.duration_s = 30.0;
  const Scenario scenario = sim::GenerateScenario(options);
  std::vector<StampedPose> inverted = scenario.camera_poses;
  for (StampedPose& pose : inverted) {
    pose.q_world_body = pose.q_world_body.conjugate();
    pose.p_world_body = -(pose.q_world_body * pose.p_world_body);
  }
  const Result<CameraVelocity> camera = CameraVelocity::Fit(inverted);
  ASSERT_TRUE(camera.ok());
  const Result<ClosedFormResult> result = SolveClosedForm(*camera, EgoVelocities(scenario));
  if (result.ok()) {
    const Errors e = ErrorsOf(*result, scenario);
    Print("inverted", e, *result);
    EXPECT_GT(result->rms_residual_mps, 0.2);
  }
}

}  // namespace
}  // namespace radcal::calib
