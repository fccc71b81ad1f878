// End-to-end tests of `radcal decode` and `radcal ego-velocity`, and of the radar transports that
// `radcal simulate` writes: the UART stream and the CAN-FD log carry exactly the CSV's frames.
#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "radcal/io/radar_csv.hpp"
#include "radcal/replay/radar_log.hpp"
#include "run_radcal.hpp"

namespace radcal {
namespace {

namespace fs = std::filesystem;
using testing_support::ReadAll;
using testing_support::RunRadcal;

class RadarCommands : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("radcal_radar_cli_test_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  void Simulate(const std::string& profile) {
    ASSERT_EQ(RunRadcal("simulate --profile " + profile + " --seed 4 --duration 6 --out " +
                        dir_.string()),
              0);
  }

  fs::path dir_;
};

// Frames with points, the only ones the CSV can hold.
std::vector<RadarFrame> WithPoints(std::vector<RadarFrame> frames) {
  std::erase_if(frames, [](const RadarFrame& frame) { return frame.points.empty(); });
  return frames;
}

TEST_F(RadarCommands, SimulatedUartAndCanFdStreamsCarryExactlyTheCsvFrames) {
  for (const std::string profile : {"handheld", "vehicle"}) {
    SCOPED_TRACE(profile);
    Simulate(profile);
    const auto csv = io::ReadRadarCsv(dir_ / "radar_detections.csv");
    ASSERT_TRUE(csv.ok()) << csv.error().ToString();
    ASSERT_GT(csv->size(), 100u);

    const auto can = replay::ReadRadarLog(dir_ / "radar_canfd.log", {});
    ASSERT_TRUE(can.ok()) << can.error().ToString();
    EXPECT_EQ(can->summary.format, replay::RadarLogFormat::kCandump);
    EXPECT_EQ(can->summary.truncated_frames + can->summary.malformed_frames, 0u);
    // Bit-exact points, frame numbers and (microsecond) stamps.
    EXPECT_TRUE(WithPoints(can->frames) == *csv);

    const auto uart = replay::ReadRadarLog(dir_ / "radar_uart.bin", {});
    ASSERT_TRUE(uart.ok()) << uart.error().ToString();
    EXPECT_EQ(uart->summary.format, replay::RadarLogFormat::kTiUart);
    std::vector<RadarFrame> uart_frames = WithPoints(uart->frames);
    ASSERT_EQ(uart_frames.size(), csv->size());
    // A raw UART capture has no host clock: its stamps come from the radar's cycle counter,
    // counted from the first frame, so they equal the CSV's up to that one offset, exactly.
    const Duration offset = (*csv)[0].stamp - uart_frames[0].stamp;
    for (std::size_t i = 0; i < uart_frames.size(); ++i) {
      uart_frames[i].stamp += offset;
      ASSERT_TRUE(uart_frames[i] == (*csv)[i]) << "frame " << i;
    }
    fs::remove_all(dir_);
  }
}

TEST_F(RadarCommands, DecodeWritesTheCsvAndSummarises) {
  Simulate("agile");
  std::string output;
  ASSERT_EQ(RunRadcal("decode --input " + (dir_ / "radar_canfd.log").string() + " --out " +
                          (dir_ / "decoded.csv").string(),
                      &output),
            0)
      << output;
  EXPECT_EQ(ReadAll(dir_ / "decoded.csv"), ReadAll(dir_ / "radar_detections.csv"));
  EXPECT_NE(output.find("candump (TI CAN-FD scheme)"), std::string::npos) << output;
  EXPECT_NE(output.find("truncated frames 0"), std::string::npos) << output;
  EXPECT_NE(output.find("TLV types        1 7"), std::string::npos) << output;
}

TEST_F(RadarCommands, EgoVelocityWritesOneRowPerFrameWithAStatus) {
  Simulate("handheld");
  std::string output;
  ASSERT_EQ(RunRadcal("ego-velocity --radar " + (dir_ / "radar_uart.bin").string() + " --out " +
                          (dir_ / "ego.csv").string(),
                      &output),
            0)
      << output;
  std::istringstream rows(ReadAll(dir_ / "ego.csv"));
  std::string line;
  std::getline(rows, line);
  EXPECT_EQ(line,
            "timestamp_s,vx,vy,vz,cov_xx,cov_xy,cov_xz,cov_yy,cov_yz,cov_zz,inliers,points,status");
  const std::vector<std::string> statuses = {
      "ok", "zero", "too_few_points", "too_few_inliers", "low_inlier_ratio", "ill_conditioned"};
  std::size_t rows_read = 0;
  std::size_t ok = 0;
  while (std::getline(rows, line)) {
    ++rows_read;
    const std::string status = line.substr(line.rfind(',') + 1);
    EXPECT_NE(std::find(statuses.begin(), statuses.end(), status), statuses.end()) << line;
    ok += status == "ok" ? 1 : 0;
    // 13 fields: velocity and covariance are empty exactly when there is no estimate.
    EXPECT_EQ(std::count(line.begin(), line.end(), ','), 12) << line;
    EXPECT_EQ(line.find(",,") == std::string::npos, status == "ok" || status == "zero") << line;
  }
  EXPECT_EQ(rows_read, 120u);  // 6 s at 20 Hz: the UART stream keeps frames without points too
  EXPECT_GT(ok, rows_read / 2);
}

TEST_F(RadarCommands, BadInputsExitWithClearMessages) {
  std::string output;
  EXPECT_EQ(RunRadcal("decode --input /no/such/file --out x.csv", &output), 1);
  EXPECT_NE(output.find("not found"), std::string::npos) << output;
  EXPECT_EQ(RunRadcal("decode --input a --format pcap --out x.csv", &output), 2);
  EXPECT_NE(output.find("unknown --format 'pcap'"), std::string::npos) << output;
  EXPECT_EQ(RunRadcal("ego-velocity --radar a --model cubic --out x.csv", &output), 2);
  EXPECT_NE(output.find("unknown --model 'cubic'"), std::string::npos) << output;
  EXPECT_EQ(RunRadcal("ego-velocity --out x.csv", &output), 2);
  EXPECT_NE(output.find("--radar is required"), std::string::npos) << output;
}

}  // namespace
}  // namespace radcal
