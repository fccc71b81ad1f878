// Replay of every recorded radar format: format detection, the known facts of the real captures
// (the README.md of the test data), and the ego-velocity estimator on the real ROS bag.
#include "radcal/replay/radar_log.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "../support/test_data.hpp"
#include "radcal/radar/doppler_noise_estimator.hpp"
#include "radcal/radar/ego_velocity_estimator.hpp"

namespace radcal::replay {
namespace {

namespace fs = std::filesystem;

constexpr double kDegree = std::numbers::pi / 180.0;

using radcal::testing::TestDataPath;
const fs::path kOobCapture = TestDataPath("ti-uart/xwr68xx_sdk3.3_oob_stream.dat");
const fs::path kChunks = TestDataPath("ti-uart/awr1843_sdk3.6_host_timestamped_chunks.bin");
const fs::path kPeopleCounting = TestDataPath("ti-uart/iwr6843_people_counting_3d_sdk3.5.bin");
const fs::path kVitalSigns = TestDataPath("ti-uart/xwr1642_sdk2.0_vital_signs.bin");
const fs::path kBag = TestDataPath("rosbag/iwr6843aop_imu_demo.bag");

RadarLog ReadOrDie(const fs::path& path, RadarLogOptions options = {}) {
  auto log = ReadRadarLog(path, options);
  EXPECT_TRUE(log.ok()) << (log.ok() ? "" : log.error().ToString());
  return log.ok() ? std::move(*log) : RadarLog{};
}

TEST(RadarLog, DetectsTheFormatOfEveryRealCapture) {
  RADCAL_SKIP_WITHOUT_TEST_DATA();
  EXPECT_EQ(*DetectRadarLogFormat(kOobCapture), RadarLogFormat::kTiUart);
  EXPECT_EQ(*DetectRadarLogFormat(kPeopleCounting), RadarLogFormat::kTiUart);
  EXPECT_EQ(*DetectRadarLogFormat(kVitalSigns), RadarLogFormat::kTiUart);
  EXPECT_EQ(*DetectRadarLogFormat(kChunks), RadarLogFormat::kTiChunks);
  EXPECT_EQ(*DetectRadarLogFormat(kBag), RadarLogFormat::kRosbag);
}

TEST(RadarLog, OutOfBoxCaptureIsStampedFromTheCycleCounter) {
  RADCAL_SKIP_WITHOUT_TEST_DATA();
  const RadarLog log = ReadOrDie(kOobCapture);
  EXPECT_EQ(log.summary.framing, "TI out-of-box demo");
  ASSERT_EQ(log.frames.size(), 101u);
  EXPECT_EQ(log.summary.frames_without_points, 4u);
  EXPECT_EQ(log.summary.zero_object_frames, 4u);
  EXPECT_EQ(log.summary.tlv_types_seen, (std::set<std::uint32_t>{1, 2, 6, 7}));
  // The first frame is at 0 s, the rest follow at the radar's own frame period (100 ms in this
  // capture). The firmware reads timeCpuCycles when it starts sending a frame, after a processing
  // time that depends on the detections, so single periods vary by that processing jitter (about
  // 0.2 ms here): each period must be within 1 ms of 100 ms per frame number, which a stamp from
  // the UART byte offset (no idle time between frames) could not meet.
  EXPECT_EQ(log.frames.front().stamp, Timestamp(0));
  for (std::size_t i = 1; i < log.frames.size(); ++i) {
    const double period_s = ToSeconds(log.frames[i].stamp - log.frames[i - 1].stamp);
    const double frames = log.frames[i].frame_number - log.frames[i - 1].frame_number;
    EXPECT_NEAR(period_s, 0.1 * frames, 1e-3) << i;
  }
}

TEST(RadarLog, PeopleCountingFramingIsChosenForItsCapture) {
  RADCAL_SKIP_WITHOUT_TEST_DATA();
  const RadarLog log = ReadOrDie(kPeopleCounting);
  EXPECT_EQ(log.summary.framing, "TI People Counting");
  EXPECT_EQ(log.frames.size(), 992u);
  EXPECT_EQ(log.summary.truncated_frames, 1u);
  EXPECT_EQ(log.summary.missing_frames, 8u);
  EXPECT_EQ(log.summary.counters.at("checksum_errors"), 0u);
}

TEST(RadarLog, HostTimestampedChunksKeepTheHostClock) {
  RADCAL_SKIP_WITHOUT_TEST_DATA();
  const RadarLog log = ReadOrDie(kChunks);
  EXPECT_EQ(log.frames.size(), 63u);
  EXPECT_EQ(log.summary.truncated_frames, 82u);
  EXPECT_EQ(log.summary.counters.at("records"), 1322u);
  // The meta file: the radar recording ran from 1762374450898 to 1762374488420 ms.
  for (const RadarFrame& frame : log.frames) {
    EXPECT_GE(frame.stamp, Timestamp(1'762'374'450'898'000'000));
    EXPECT_LE(frame.stamp, Timestamp(1'762'374'488'420'000'000));
  }
}

TEST(RadarLog, RosbagGivesAllScansAndPoints) {
  RADCAL_SKIP_WITHOUT_TEST_DATA();
  const RadarLog log = ReadOrDie(kBag);
  EXPECT_EQ(log.summary.framing, "sensor_msgs/PointCloud2 on /ti_mmwave/radar_scan_pcl");
  EXPECT_EQ(log.summary.frames, 412u);
  EXPECT_EQ(log.summary.points, 17'872u);
  RadarLogOptions wrong_topic;
  wrong_topic.rosbag_topic = "/sensor_platform/imu";
  const auto log_of_imu = ReadRadarLog(kBag, wrong_topic);
  ASSERT_FALSE(log_of_imu.ok());
  EXPECT_EQ(log_of_imu.error().code, ErrorCode::kInvalidArgument) << log_of_imu.error().ToString();
}

// The handheld rig of the bag stands still at first, then moves. With the default options every
// scan has enough points (19..87), so every scan must give an estimate (ok when moving, zero at
// rest), and consecutive estimates 0.1 s apart must be continuous: a handheld rig accelerates
// by well under 5 m/s^2, so the velocity changes by less than 0.5 m/s from scan to scan.
TEST(RadarLog, EgoVelocityOnTheRealBagIsCompleteAndContinuous) {
  RADCAL_SKIP_WITHOUT_TEST_DATA();
  const RadarLog log = ReadOrDie(kBag);
  radar::EgoVelocityEstimator estimator(radar::EgoVelocityOptions{});
  std::size_t moving = 0;
  std::optional<Eigen::Vector3d> previous;
  double largest_step_mps = 0;
  for (const RadarFrame& frame : log.frames) {
    ASSERT_GE(frame.points.size(), 15u);
    const radar::EgoVelocityResult result = estimator.Estimate(frame);
    ASSERT_TRUE(radar::HasEstimate(result.status))
        << frame.frame_number << ": " << radar::ToString(result.status);
    moving += result.status == radar::EgoVelocityStatus::kOk ? 1 : 0;
    if (previous)
      largest_step_mps = std::max(largest_step_mps, (result.v_r_mps - *previous).norm());
    previous = result.v_r_mps;
  }
  EXPECT_GT(moving, 150u);
  EXPECT_LT(largest_step_mps, 0.5);
}

// The same rig's noise, measured (doppler_noise_estimator.hpp): the handheld sweeps show the
// azimuth noise, which must come out in the range a TI sensor's angle estimate can have (a few
// tenths of a degree to a few degrees; outside it the regression, not the radar, is wrong), and
// the Doppler noise without it no larger than with it. Measured: 0.042 m/s, 0.040 m/s without
// an azimuth noise of 0.91 deg; the elevation noise does not show.
TEST(RadarLog, RealBagShowsItsAzimuthNoise) {
  RADCAL_SKIP_WITHOUT_TEST_DATA();
  const RadarLog log = ReadOrDie(kBag);
  const Result<radar::DopplerNoiseEstimate> noise = radar::EstimateDopplerNoise(log.frames, {});
  ASSERT_TRUE(noise.ok()) << noise.error().ToString();
  ASSERT_TRUE(noise->azimuth_sigma_rad.has_value());
  EXPECT_GE(*noise->azimuth_sigma_rad, 0.3 * kDegree);
  EXPECT_LE(*noise->azimuth_sigma_rad, 3.0 * kDegree);
  EXPECT_LE(noise->doppler_only_sigma_mps, noise->sigma_mps);
  EXPECT_GT(noise->doppler_only_sigma_mps, 0.5 * noise->sigma_mps);
}

TEST(RadarLog, MissingAndUnknownFilesGiveClearErrors) {
  const auto missing = ReadRadarLog(TestDataPath("no-such-file.bin"), {});
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().code, ErrorCode::kNotFound);

  const fs::path junk = fs::temp_directory_path() / "radcal_replay_junk.bin";
  std::ofstream(junk) << "this is not a radar log\n";
  const auto unknown = ReadRadarLog(junk, {});
  fs::remove(junk);
  ASSERT_FALSE(unknown.ok());
  EXPECT_EQ(unknown.error().code, ErrorCode::kParseError);
  EXPECT_NE(unknown.error().message.find("unknown radar log format"), std::string::npos);
}

// Recorded pace on a manual clock: three frames 0.2 s apart arrive at 0, 0.2 and 0.4 s at speed 1
// and at 0, 0.05 and 0.1 s at speed 4.
TEST(RadarLog, RecordedPaceDeliversFramesWhenTheyAreDue) {
  const fs::path csv = fs::temp_directory_path() / ("radcal_pace_" + std::to_string(getpid()));
  std::ofstream(csv) << "timestamp_s,frame,x,y,z,doppler,snr_db,noise_db\n"
                     << "100.000000000,1,1,2,0,0.5,10,1\n"
                     << "100.200000000,2,1,2,0,0.5,10,1\n"
                     << "100.400000000,3,1,2,0,0.5,10,1\n";
  for (const double speed : {1.0, 4.0}) {
    platform::ManualClock clock(Timestamp(5'000'000'000));
    RadarLogOptions options;
    options.pace = ReplayPace::kRecorded;
    options.speed = speed;
    options.clock = &clock;
    std::vector<Duration> arrivals;
    const Timestamp start = clock.Now();
    const auto summary = ReplayRadarLog(
        csv, options, [&](RadarFrame&&) { arrivals.push_back(clock.Now() - start); });
    ASSERT_TRUE(summary.ok()) << summary.error().ToString();
    ASSERT_EQ(arrivals.size(), 3u);
    for (std::size_t k = 0; k < 3; ++k) {
      const Duration due = DurationFromSeconds(0.2 * static_cast<double>(k) / speed);
      EXPECT_EQ(arrivals[k], due) << "speed " << speed << " frame " << k;
    }
    EXPECT_EQ(clock.sleeps().size(), 2u) << "speed " << speed;  // the first frame is due at once
  }
  RadarLogOptions invalid;
  invalid.speed = 0;
  EXPECT_FALSE(ReplayRadarLog(csv, invalid, [](RadarFrame&&) {}).ok());
  fs::remove(csv);
}

TEST(RadarLog, FormatNamesRoundTrip) {
  for (const char* name : {"auto", "csv", "ti-uart", "ti-chunks", "candump", "rosbag"}) {
    const auto format = RadarLogFormatFromString(name);
    ASSERT_TRUE(format.has_value()) << name;
    EXPECT_STREQ(ToString(*format), name);
  }
  EXPECT_FALSE(RadarLogFormatFromString("pcap").has_value());
}

}  // namespace
}  // namespace radcal::replay
