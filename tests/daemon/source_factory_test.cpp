// The source factory opens every kind of source a configuration can name, and says clearly which
// radar or camera could not be opened and why.
#include "radcal/daemon/source_factory.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "../serial/pseudo_terminal.hpp"
#include "radcal/ti_mmwave/frame_packet.hpp"
#include "temp_folder.hpp"

namespace radcal::daemon {
namespace {

using std::chrono::seconds;

constexpr char kIntrinsics[] = R"(%YAML:1.0
---
image_width: 64
image_height: 48
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 50., 0., 32., 0., 50., 24., 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ 0., 0., 0., 0., 0. ]
)";

class SourceFactoryTest : public ::testing::Test {
 protected:
  std::filesystem::path Path(const std::string& name) const { return folder_.path() / name; }

  RadarConfig& Radar() { return config_.radars.front(); }

  radcal::testing::TempFolder folder_;
  DaemonConfig config_;
};

TEST_F(SourceFactoryTest, ReplayRadarAndTumCameraStreamTheirFiles) {
  std::ofstream uart(Path("radar.dat"), std::ios::binary);
  for (std::uint32_t k = 0; k < 3; ++k) {
    RadarFrame frame;
    frame.frame_number = 7 + k;
    frame.points.push_back(RadarPoint{1.0f, 5.0f, 0.0f, -0.5f, 10.0f, 1.0f});
    const std::vector<std::uint8_t> packet = ti_mmwave::EncodeFramePacket(frame);
    uart.write(reinterpret_cast<const char*>(packet.data()),
               static_cast<std::streamsize>(packet.size()));
  }
  uart.close();
  Radar().source = RadarSource::kReplay;
  Radar().replay.file = Path("radar.dat").string();
  Radar().replay.format = ReplayFormat::kTiUart;
  Result<std::unique_ptr<sources::RadarSource>> radar = OpenRadarSource(config_, Radar());
  ASSERT_TRUE(radar.ok()) << radar.error().ToString();
  RadarFrame frame;
  ASSERT_EQ((*radar)->Next(seconds(5), &frame), sources::NextResult::kItem);
  EXPECT_EQ(frame.frame_number, 7u);
  EXPECT_EQ((*radar)->Health().queue_capacity, config_.queues.radar_frames);

  std::ofstream(Path("poses.tum")) << "1.0 0 0 0 0 0 0 1\n1.1 0.1 0 0 0 0 0 1\n";
  config_.camera.source = CameraSource::kTum;
  config_.camera.tum.file = Path("poses.tum").string();
  Result<std::unique_ptr<sources::CameraPoseSource>> camera = OpenCameraPoseSource(config_);
  ASSERT_TRUE(camera.ok()) << camera.error().ToString();
  StampedPose pose;
  ASSERT_EQ((*camera)->Next(seconds(5), &pose), sources::NextResult::kItem);
  EXPECT_EQ(pose.stamp, Timestamp::FromSeconds(1.0));
  EXPECT_EQ((*camera)->Health().queue_capacity, config_.queues.camera_poses);
}

TEST_F(SourceFactoryTest, SerialRadarOpensItsDeviceOrSaysWhyNot) {
  serial::testing::PseudoTerminal pty;
  ASSERT_TRUE(pty.ok());
  Radar().name = "front";
  Radar().source = RadarSource::kSerial;
  Radar().serial.device = pty.slave_path();
  Result<std::unique_ptr<sources::RadarSource>> radar = OpenRadarSource(config_, Radar());
  ASSERT_TRUE(radar.ok()) << radar.error().ToString();
  EXPECT_EQ((*radar)->Health().description, "serial " + pty.slave_path() + " at 921600 Bd");
  (*radar)->Stop();

  Radar().serial.device = Path("no-radar").string();
  radar = OpenRadarSource(config_, Radar());
  ASSERT_FALSE(radar.ok());
  EXPECT_EQ(radar.error().message.rfind("radar front: serial " + Path("no-radar").string(), 0), 0u)
      << radar.error().message;
}

TEST_F(SourceFactoryTest, CanRadarNamesTheInterfaceThatCannotBeOpened) {
  Radar().name = "rear";
  Radar().source = RadarSource::kCan;
  Radar().can.interface = "radcalnone0";
  Radar().can.sensor_offset = 0x100;
  Result<std::unique_ptr<sources::RadarSource>> radar = OpenRadarSource(config_, Radar());
  // No interface of that name exists (and this kernel may have no SocketCAN at all).
  ASSERT_FALSE(radar.ok());
  EXPECT_EQ(
      radar.error().message.rfind("radar rear: can radcalnone0 (fd, sensor offset 0x100): ", 0), 0u)
      << radar.error().message;
}

TEST_F(SourceFactoryTest, LcmCameraSubscribes) {
  config_.camera.source = CameraSource::kLcm;
  config_.camera.lcm.url = "memq://";
  Result<std::unique_ptr<sources::CameraPoseSource>> camera = OpenCameraPoseSource(config_);
  ASSERT_TRUE(camera.ok()) << camera.error().ToString();
  EXPECT_EQ((*camera)->Health().description, "lcm memq:// channel RADCAL_CAMERA_POSE");
  StampedPose pose;
  EXPECT_EQ((*camera)->Next(std::chrono::milliseconds(10), &pose), sources::NextResult::kTimeout);

  config_.camera.lcm.url = "nosuchprovider://";
  camera = OpenCameraPoseSource(config_);
  ASSERT_FALSE(camera.ok());
  EXPECT_EQ(camera.error().message.rfind("camera: lcm nosuchprovider://", 0), 0u)
      << camera.error().message;
}

TEST_F(SourceFactoryTest, EurocFramesGoThroughTheConfiguredMode) {
  std::ofstream(Path("intrinsics.yaml")) << kIntrinsics;
  std::filesystem::create_directories(Path("cam0/data"));
  std::ofstream csv(Path("cam0/data.csv"));
  csv << "#timestamp [ns],filename\n";
  for (int k = 0; k < 3; ++k) {
    const std::string name = std::to_string(1'000'000'000 + k * 50'000'000) + ".png";
    ASSERT_TRUE(cv::imwrite(Path("cam0/data/" + name).string(),
                            cv::Mat(48, 64, CV_8UC1, cv::Scalar(40 * k))));
    csv << 1'000'000'000 + k * 50'000'000 << "," << name << "\n";
  }
  csv.close();
  config_.camera.source = CameraSource::kEuroc;
  config_.camera.euroc.folder = Path("cam0").string();
  config_.camera.intrinsics = Path("intrinsics.yaml").string();
  config_.camera.mode = CameraPoseMode::kChessboard;
  Result<std::unique_ptr<sources::CameraPoseSource>> camera = OpenCameraPoseSource(config_);
  ASSERT_TRUE(camera.ok()) << camera.error().ToString();
  StampedPose pose;
  // Blank frames show no board: every frame is counted without a pose, and the recording ends.
  EXPECT_EQ((*camera)->Next(seconds(10), &pose), sources::NextResult::kEnded);
  std::uint64_t without_pose = 0;
  for (const auto& [name, count] : (*camera)->Health().errors) {
    if (name.rfind("no_pose_", 0) == 0) without_pose += count;
  }
  EXPECT_EQ(without_pose, 3u);
}

TEST_F(SourceFactoryTest, FrameCamerasSayWhatIsMissing) {
  config_.camera.source = CameraSource::kV4l2;
  config_.camera.v4l2.device = "/dev/radcal-no-camera";
  config_.camera.intrinsics = Path("missing.yaml").string();
  Result<std::unique_ptr<sources::CameraPoseSource>> camera = OpenCameraPoseSource(config_);
  ASSERT_FALSE(camera.ok());
  EXPECT_EQ(camera.error().message.rfind("camera: intrinsics " + Path("missing.yaml").string(), 0),
            0u)
      << camera.error().message;

  std::ofstream(Path("intrinsics.yaml")) << kIntrinsics;
  config_.camera.intrinsics = Path("intrinsics.yaml").string();
  camera = OpenCameraPoseSource(config_);
  ASSERT_FALSE(camera.ok());
  EXPECT_NE(camera.error().message.find("/dev/radcal-no-camera"), std::string::npos)
      << camera.error().message;

  config_.camera.source = CameraSource::kEuroc;
  config_.camera.euroc.folder = Path("no-folder").string();
  camera = OpenCameraPoseSource(config_);
  ASSERT_FALSE(camera.ok());
  EXPECT_NE(camera.error().message.find("no-folder"), std::string::npos) << camera.error().message;
}

}  // namespace
}  // namespace radcal::daemon
