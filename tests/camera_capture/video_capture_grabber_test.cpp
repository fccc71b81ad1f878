#include "radcal/camera_capture/video_capture_grabber.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <opencv2/core/utility.hpp>
#include <opencv2/videoio.hpp>
#include <string>
#include <thread>
#include <vector>

#include "camera_capture_test_support.hpp"
#include "radcal/platform/clock.hpp"
#include "temp_folder.hpp"

namespace radcal::camera_capture {
namespace {

using namespace std::chrono_literals;
using testing::DrainAll;
using testing::Eventually;
using ::testing::HasSubstr;
using testing::LogCapture;
using testing::StartCapture;
namespace fs = std::filesystem;

constexpr int kFps = 20;
constexpr int kVideoFrames = 30;

/// Writes an MJPG AVI of kVideoFrames 64x48 frames at kFps; frame i is a flat gray 8 * i.
void WriteVideo(const fs::path& path) {
  cv::VideoWriter writer(path.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), kFps,
                         cv::Size(64, 48));
  ASSERT_TRUE(writer.isOpened()) << "cannot write " << path;
  for (int i = 0; i < kVideoFrames; ++i) {
    writer.write(cv::Mat(48, 64, CV_8UC3, cv::Scalar::all(8 * i)));
  }
}

CameraCaptureOptions OfflineOptions() {
  CameraCaptureOptions options;
  options.overflow = OverflowPolicy::kWaitForRoom;
  options.initial_backoff = 10ms;
  options.max_backoff = 40ms;
  return options;
}

void ExpectVideoFrames(const std::vector<CapturedFrame>& frames, Timestamp start) {
  ASSERT_EQ(frames.size(), static_cast<std::size_t>(kVideoFrames));
  for (std::size_t i = 0; i < frames.size(); ++i) {
    // Presentation time i / fps, reported by OpenCV in double milliseconds: exact to far below a
    // microsecond, and a whole frame period (50 ms) from its neighbours.
    const Timestamp expected =
        start + Duration(static_cast<std::int64_t>(i) * 1'000'000'000 / kFps);
    EXPECT_NEAR(static_cast<double>((frames[i].stamp - expected).count()), 0.0, 1000.0) << i;
    EXPECT_EQ(frames[i].stamp_source, StampSource::kDriver);
    EXPECT_EQ(frames[i].sequence, i);
    ASSERT_EQ(frames[i].image.type(), CV_8UC3);
    EXPECT_EQ(frames[i].image.size(), cv::Size(64, 48));
    // MJPEG of a flat image is within a few levels of it (quantisation of the DC term).
    EXPECT_NEAR(cv::mean(frames[i].image)[0], 8.0 * static_cast<double>(i), 3.0) << i;
  }
}

TEST(VideoCaptureGrabberTest, VideoFileIsReadBackWithEveryFrameAndItsStamp) {
  radcal::testing::TempFolder temp;
  const fs::path video = temp.path() / "drive.avi";
  WriteVideo(video);
  VideoCaptureGrabberOptions options;
  options.kind = VideoSourceKind::kVideoFile;
  options.target = video.string();
  options.file_start = Timestamp(1'700'000'000'123'456'789);
  auto capture = StartCapture(MakeVideoCaptureGrabber(options), OfflineOptions());
  ASSERT_TRUE(capture);
  ExpectVideoFrames(DrainAll(*capture), options.file_start);
  const CameraCaptureStats stats = capture->stats();
  EXPECT_TRUE(stats.finished);
  EXPECT_EQ(stats.corrupt + stats.late + stats.dropped, 0u);
}

// The file is not there when the capture starts (a recording still being copied): the capture
// waits with backoff and reads it once it appears.
TEST(VideoCaptureGrabberTest, VideoFileThatAppearsLaterIsOpenedAfterBackoff) {
  LogCapture log;
  radcal::testing::TempFolder temp;
  const fs::path video = temp.path() / "late.avi";
  VideoCaptureGrabberOptions options;
  options.kind = VideoSourceKind::kVideoFile;
  options.target = video.string();
  auto capture = StartCapture(MakeVideoCaptureGrabber(options), OfflineOptions());
  ASSERT_TRUE(capture);
  ASSERT_TRUE(Eventually([&] { return capture->stats().open_failures >= 3; }));
  // Written under another name and renamed, so the capture never sees half a file.
  const fs::path partial = temp.path() / "late.partial.avi";
  WriteVideo(partial);
  fs::rename(partial, video);
  ExpectVideoFrames(DrainAll(*capture), Timestamp(0));
  EXPECT_EQ(log.Warnings("late.avi: no such file or device"), 1);
  EXPECT_EQ(log.Lines("opened video file"), 1);
}

/// The "Video I/O" section of the build information has a line "GStreamer:   YES (1.22.0)".
bool OpenCvHasGStreamer() {
  const std::string info = cv::getBuildInformation();
  const std::size_t key = info.find("GStreamer:");
  if (key == std::string::npos) return false;
  const std::size_t value = info.find_first_not_of(' ', key + std::string("GStreamer:").size());
  return value != std::string::npos && info.compare(value, 3, "YES") == 0;
}

TEST(VideoCaptureGrabberTest, GStreamerTestPipelineDeliversHostStampedFrames) {
  if (!OpenCvHasGStreamer()) {
    GTEST_SKIP() << "this OpenCV is built without GStreamer (cv::getBuildInformation())";
  }
  constexpr int kBuffers = 12;
  VideoCaptureGrabberOptions options;
  options.kind = VideoSourceKind::kGStreamer;
  options.target = "videotestsrc num-buffers=" + std::to_string(kBuffers) +
                   " ! video/x-raw,width=80,height=60,framerate=30/1 ! videoconvert ! appsink";
  options.pipeline_end_is_loss = false;  // a finite test pipeline
  const Timestamp before = platform::MonotonicNow();
  auto capture = StartCapture(MakeVideoCaptureGrabber(options), OfflineOptions());
  ASSERT_TRUE(capture);
  const std::vector<CapturedFrame> frames = DrainAll(*capture);
  const Timestamp after = platform::MonotonicNow();
  ASSERT_EQ(frames.size(), static_cast<std::size_t>(kBuffers)) << "frames from the pipeline";
  for (std::size_t i = 0; i < frames.size(); ++i) {
    EXPECT_EQ(frames[i].stamp_source, StampSource::kHostMonotonic);
    EXPECT_GE(frames[i].stamp, before);
    EXPECT_LE(frames[i].stamp, after);
    if (i > 0) {
      EXPECT_GT(frames[i].stamp, frames[i - 1].stamp);
    }
    EXPECT_EQ(frames[i].image.type(), CV_8UC3);
    EXPECT_EQ(frames[i].image.size(), cv::Size(80, 60));
  }
  EXPECT_EQ(capture->stats().disconnects, 0u);
}

// A V4L2 device without the hardware: VideoCaptureGrabber's V4L2 logic (device path, CAP_V4L2,
// driver stamps, loss when the node goes away) runs against a backend that plays the driver. The
// "device node" is a file the test creates and removes, as udev does on plug and unplug.
class FakeV4l2Backend final : public VideoBackend {
 public:
  enum class DriverClock { kMonotonic, kNone, kEpoch };

  FakeV4l2Backend(fs::path node, DriverClock clock) : node_(std::move(node)), clock_(clock) {}

  bool Open(const std::string& target, int api_preference) override {
    const std::lock_guard lock(mutex_);
    opened_target_ = target;
    opened_api_ = api_preference;
    open_ = fs::exists(node_) && target == node_.string() && api_preference == cv::CAP_V4L2;
    return open_;
  }
  void Release() override { open_ = false; }
  bool Grab() override {
    std::this_thread::sleep_for(2ms);  // a 500 Hz camera
    if (!open_ || !fs::exists(node_)) return false;
    // The driver stamped the frame 3 ms ago, in whole microseconds like a timeval.
    driver_us_ = (platform::MonotonicNow().ns() - 3'000'000) / 1000;
    ++frames_;
    return true;
  }
  bool Retrieve(cv::Mat& image) override {
    image = cv::Mat(6, 8, CV_8UC3, cv::Scalar::all(frames_ % 256));
    return true;
  }
  double Get(int property) const override {
    if (property != cv::CAP_PROP_POS_MSEC) return 0;
    switch (clock_) {
      case DriverClock::kMonotonic:
        return static_cast<double>(driver_us_) / 1000.0;
      case DriverClock::kNone:
        return 0;
      case DriverClock::kEpoch:  // a driver on CLOCK_REALTIME: decades away from monotonic
        return 1.7e12 + static_cast<double>(driver_us_) / 1000.0;
    }
    return 0;
  }

  std::int64_t last_driver_us() const { return driver_us_; }
  std::string opened_target() const {
    const std::lock_guard lock(mutex_);
    return opened_target_;
  }

 private:
  fs::path node_;
  DriverClock clock_;
  std::atomic<bool> open_{false};
  std::atomic<std::int64_t> driver_us_{0};
  std::atomic<int> frames_{0};
  mutable std::mutex mutex_;
  std::string opened_target_;
  int opened_api_ = -1;
};

VideoCaptureGrabberOptions V4l2Options(const fs::path& node) {
  VideoCaptureGrabberOptions options;
  options.kind = VideoSourceKind::kV4l2Device;
  options.target = node.string();
  return options;
}

TEST(VideoCaptureGrabberTest, V4l2IndexNamesTheDeviceNode) {
  VideoCaptureGrabberOptions options;
  options.kind = VideoSourceKind::kV4l2Device;
  options.target = "3";
  VideoCaptureGrabber grabber(options, MakeOpenCvVideoBackend(), platform::MonotonicNow);
  EXPECT_EQ(grabber.resolved_target(), "/dev/video3");
  EXPECT_EQ(grabber.Describe(), "V4L2 device /dev/video3");
  EXPECT_TRUE(grabber.stamps_on_host_clock());
  // No camera on this machine, or not at index 3: either way a precise reason.
  if (!fs::exists("/dev/video3")) {
    const Status status = grabber.Open();
    ASSERT_FALSE(status.ok());
    EXPECT_EQ(status.error().code, ErrorCode::kNotFound);
    EXPECT_THAT(status.error().message, HasSubstr("/dev/video3: no such file or device"));
  }
}

TEST(VideoCaptureGrabberTest, V4l2DriverStampsAreUsedExactly) {
  radcal::testing::TempFolder temp;
  const fs::path node = temp.path() / "video0";
  std::ofstream(node).put('\0');
  auto backend = std::make_unique<FakeV4l2Backend>(node, FakeV4l2Backend::DriverClock::kMonotonic);
  FakeV4l2Backend* fake = backend.get();
  VideoCaptureGrabber grabber(V4l2Options(node), std::move(backend), platform::MonotonicNow);
  ASSERT_TRUE(grabber.Open().ok());
  EXPECT_EQ(fake->opened_target(), node.string());
  for (int i = 0; i < 5; ++i) {
    const GrabOutcome outcome = grabber.Grab();
    ASSERT_EQ(outcome.status, GrabStatus::kFrame);
    EXPECT_EQ(outcome.stamp_source, StampSource::kDriver);
    // Microseconds in double milliseconds round-trip to the nanosecond at monotonic magnitudes.
    EXPECT_EQ(outcome.stamp.ns(), fake->last_driver_us() * 1000);
  }
  EXPECT_EQ(grabber.rejected_driver_stamps(), 0u);
}

TEST(VideoCaptureGrabberTest, V4l2WithoutPlausibleDriverStampsFallsBackToHostTime) {
  radcal::testing::TempFolder temp;
  const fs::path node = temp.path() / "video0";
  std::ofstream(node).put('\0');
  for (const auto clock :
       {FakeV4l2Backend::DriverClock::kNone, FakeV4l2Backend::DriverClock::kEpoch}) {
    VideoCaptureGrabber grabber(V4l2Options(node), std::make_unique<FakeV4l2Backend>(node, clock),
                                platform::MonotonicNow);
    ASSERT_TRUE(grabber.Open().ok());
    const Timestamp before = platform::MonotonicNow();
    const GrabOutcome outcome = grabber.Grab();
    const Timestamp after = platform::MonotonicNow();
    ASSERT_EQ(outcome.status, GrabStatus::kFrame);
    EXPECT_EQ(outcome.stamp_source, StampSource::kHostMonotonic);
    EXPECT_GE(outcome.stamp, before);
    EXPECT_LE(outcome.stamp, after);
    EXPECT_EQ(grabber.rejected_driver_stamps(),
              clock == FakeV4l2Backend::DriverClock::kEpoch ? 1u : 0u);
  }
}

// Unplug and replug: the grab fails because the node is gone, the capture counts a disconnect,
// retries with backoff while the node is absent, reopens it when it returns, and the stream goes
// on with increasing sequence numbers and stamps.
TEST(VideoCaptureGrabberTest, V4l2DeviceThatIsUnpluggedAndReplugged) {
  LogCapture log;
  radcal::testing::TempFolder temp;
  const fs::path node = temp.path() / "video0";
  std::ofstream(node).put('\0');
  auto grabber = std::make_unique<VideoCaptureGrabber>(
      V4l2Options(node),
      std::make_unique<FakeV4l2Backend>(node, FakeV4l2Backend::DriverClock::kMonotonic),
      platform::MonotonicNow);
  CameraCaptureOptions options;
  options.initial_backoff = 5ms;
  options.max_backoff = 20ms;
  auto capture = StartCapture(std::move(grabber), options);
  ASSERT_TRUE(capture);
  std::vector<CapturedFrame> frames;
  const auto take = [&](std::size_t n) {
    CapturedFrame frame;
    while (frames.size() < n && capture->Next(2s, &frame) == NextResult::kFrame) {
      frames.push_back(frame);
    }
    return frames.size() >= n;
  };
  ASSERT_TRUE(take(5));
  fs::remove(node);
  ASSERT_TRUE(Eventually([&] { return capture->stats().disconnects == 1; }));
  ASSERT_TRUE(Eventually([&] { return capture->stats().open_failures >= 2; }));
  EXPECT_FALSE(capture->stats().connected);
  // Frames queued before the loss may still arrive; then the consumer waits in vain.
  CapturedFrame frame;
  while (capture->Next(50ms, &frame) == NextResult::kFrame) frames.push_back(frame);
  const std::size_t before_replug = frames.size();
  std::ofstream(node).put('\0');
  ASSERT_TRUE(take(before_replug + 5));
  const CameraCaptureStats stats = capture->stats();
  EXPECT_EQ(stats.disconnects, 1u);
  EXPECT_EQ(stats.reconnects, 1u);
  EXPECT_GE(stats.stalls, 1u);
  for (std::size_t i = 1; i < frames.size(); ++i) {
    EXPECT_GT(frames[i].sequence, frames[i - 1].sequence);
    EXPECT_GT(frames[i].stamp, frames[i - 1].stamp);
    EXPECT_EQ(frames[i].stamp_source, StampSource::kDriver);
  }
  EXPECT_EQ(log.Warnings("device node is gone"), 1);
  EXPECT_EQ(log.Lines("reconnected V4L2 device"), 1);
}

}  // namespace
}  // namespace radcal::camera_capture
