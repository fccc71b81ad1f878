#include "radcal/camera_capture/euroc_folder_grabber.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "camera_capture_test_support.hpp"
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

// EuRoC stamps are Unix-epoch nanoseconds; these are beyond 2^53, where a double in seconds (or
// even in nanoseconds) would no longer hold them exactly.
constexpr std::int64_t kFirstNs = 1403636579763555584;
constexpr std::int64_t kPeriodNs = 50'000'001;  // odd on purpose: no rounding may hide

/// Writes a EuRoC camera folder: the csv lines as given, and one image per (name, value) pair.
class EurocFolder {
 public:
  explicit EurocFolder(const fs::path& root) : root_(root) {
    fs::create_directories(root_ / "data");
  }

  void WriteCsv(const std::vector<std::string>& lines) const {
    std::ofstream out(root_ / "data.csv");
    out << "#timestamp [ns],filename\n";
    for (const std::string& line : lines) out << line << "\n";
  }
  /// A gray (or BGR) image whose every pixel is `value`, in the format its extension names.
  void WriteImage(const std::string& name, int value, bool color = false) const {
    const cv::Mat image(12, 16, color ? CV_8UC3 : CV_8UC1,
                        cv::Scalar(value, value / 2, 255 - value));
    ASSERT_TRUE(cv::imwrite((root_ / "data" / name).string(), image)) << name;
  }
  void WriteBytes(const std::string& name, const std::string& bytes) const {
    std::ofstream(root_ / "data" / name, std::ios::binary) << bytes;
  }
  const fs::path& path() const { return root_; }

 private:
  fs::path root_;
};

std::string Line(std::int64_t ns, const std::string& name) {
  return std::to_string(ns) + "," + name;
}

CameraCaptureOptions OfflineOptions() {
  CameraCaptureOptions options;
  options.overflow = OverflowPolicy::kWaitForRoom;
  options.initial_backoff = 5ms;
  options.max_backoff = 20ms;
  return options;
}

TEST(EurocFolderGrabberTest, PngFolderDeliversEveryImageWithItsExactStamp) {
  radcal::testing::TempFolder temp;
  EurocFolder folder(temp.path() / "cam0");
  std::vector<std::string> lines;
  for (int i = 0; i < 8; ++i) {
    const std::string name = std::to_string(kFirstNs + i * kPeriodNs) + ".png";
    lines.push_back(Line(kFirstNs + i * kPeriodNs, name));
    folder.WriteImage(name, 10 * i);
  }
  folder.WriteCsv(lines);
  auto capture =
      StartCapture(std::make_unique<EurocFolderGrabber>(folder.path()), OfflineOptions());
  ASSERT_TRUE(capture);
  const std::vector<CapturedFrame> frames = DrainAll(*capture);
  ASSERT_EQ(frames.size(), 8u);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    EXPECT_EQ(frames[i].stamp.ns(), kFirstNs + static_cast<std::int64_t>(i) * kPeriodNs);
    EXPECT_EQ(frames[i].stamp_source, StampSource::kDriver);
    EXPECT_EQ(frames[i].sequence, i);
    ASSERT_EQ(frames[i].image.type(), CV_8UC1);
    EXPECT_EQ(frames[i].image.size(), cv::Size(16, 12));
    // PNG is lossless.
    EXPECT_EQ(frames[i].image.at<std::uint8_t>(5, 7), 10 * i);
  }
  EXPECT_TRUE(capture->stats().finished);
}

TEST(EurocFolderGrabberTest, JpegFolderDeliversBgrImages) {
  radcal::testing::TempFolder temp;
  EurocFolder folder(temp.path() / "cam0");
  std::vector<std::string> lines;
  for (int i = 0; i < 3; ++i) {
    const std::string name = "frame" + std::to_string(i) + ".jpg";
    lines.push_back(Line(kFirstNs + i * kPeriodNs, name));
    folder.WriteImage(name, 60 * i + 20, /*color=*/true);
  }
  // A csv written on Windows.
  for (std::string& line : lines) line += "\r";
  folder.WriteCsv(lines);
  auto capture =
      StartCapture(std::make_unique<EurocFolderGrabber>(folder.path()), OfflineOptions());
  ASSERT_TRUE(capture);
  const std::vector<CapturedFrame> frames = DrainAll(*capture);
  ASSERT_EQ(frames.size(), 3u);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    EXPECT_EQ(frames[i].stamp.ns(), kFirstNs + static_cast<std::int64_t>(i) * kPeriodNs);
    ASSERT_EQ(frames[i].image.type(), CV_8UC3);
    const cv::Vec3b pixel = frames[i].image.at<cv::Vec3b>(6, 8);
    const int value = 60 * static_cast<int>(i) + 20;
    // JPEG of a uniform image: chroma subsampling and quantisation move a flat colour by a few
    // levels at most (default quality 95).
    EXPECT_NEAR(pixel[0], value, 4);
    EXPECT_NEAR(pixel[1], value / 2, 4);
    EXPECT_NEAR(pixel[2], 255 - value, 4);
  }
}

// Every kind of damage in one folder: each is counted and logged with where it is, and every good
// image is still delivered.
TEST(EurocFolderGrabberTest, DamagedEntriesAreCountedLoggedAndTheRestDelivered) {
  LogCapture log;
  radcal::testing::TempFolder temp;
  EurocFolder folder(temp.path() / "cam0");
  folder.WriteImage("a.png", 1);
  folder.WriteImage("b.png", 2);
  folder.WriteBytes("corrupt.png", "\x89PNG\r\n\x1a\n this is not a PNG stream");
  folder.WriteImage("c.png", 3);
  folder.WriteImage("back.png", 4);
  folder.WriteImage("d.png", 5);
  folder.WriteCsv({
      Line(kFirstNs, "a.png"),                        // csv line 2 (after the header)
      Line(kFirstNs + kPeriodNs, "missing.png"),      // 3: no such file
      "",                                             // 4: blank, skipped
      Line(kFirstNs + 2 * kPeriodNs, "b.png"),        // 5
      "1403636579x,c.png",                            // 6: malformed stamp
      "no comma here",                                // 7: malformed
      Line(kFirstNs + 3 * kPeriodNs, ""),             // 8: empty file name
      Line(kFirstNs + 4 * kPeriodNs, "corrupt.png"),  // 9: undecodable
      Line(kFirstNs + 5 * kPeriodNs, "c.png"),        // 10
      Line(kFirstNs + 1 * kPeriodNs, "back.png"),     // 11: stamp goes backwards
      Line(kFirstNs + 6 * kPeriodNs, "d.png"),        // 12
  });
  auto capture =
      StartCapture(std::make_unique<EurocFolderGrabber>(folder.path()), OfflineOptions());
  ASSERT_TRUE(capture);
  const std::vector<CapturedFrame> frames = DrainAll(*capture);
  ASSERT_EQ(frames.size(), 4u);
  const std::vector<std::int64_t> expected_ns = {
      kFirstNs, kFirstNs + 2 * kPeriodNs, kFirstNs + 5 * kPeriodNs, kFirstNs + 6 * kPeriodNs};
  const std::vector<int> expected_value = {1, 2, 3, 5};
  for (std::size_t i = 0; i < frames.size(); ++i) {
    EXPECT_EQ(frames[i].stamp.ns(), expected_ns[i]);
    EXPECT_EQ(frames[i].image.at<std::uint8_t>(0, 0), expected_value[i]);
  }
  const CameraCaptureStats stats = capture->stats();
  EXPECT_EQ(stats.missing, 1u);
  EXPECT_EQ(stats.malformed, 3u);
  EXPECT_EQ(stats.corrupt, 1u);
  EXPECT_EQ(stats.late, 1u);
  EXPECT_EQ(stats.grabbed, 5u);
  EXPECT_EQ(stats.delivered, 4u);
  EXPECT_EQ(stats.disconnects, 0u);
  EXPECT_EQ(log.Warnings("missing.png: listed at"), 1);
  EXPECT_EQ(log.Warnings("data.csv:6: timestamp '1403636579x' is not an integer"), 1);
  EXPECT_EQ(log.Warnings("data.csv:7: expected '<timestamp ns>,<file name>'"), 1);
  EXPECT_EQ(log.Warnings("data.csv:8: file name is empty"), 1);
  EXPECT_EQ(log.Warnings("corrupt.png: cannot be decoded"), 1);
  EXPECT_EQ(log.Warnings("late frame dropped"), 1);
  EXPECT_EQ(log.Warnings(std::to_string(kFirstNs + kPeriodNs) + " ns is not after the previous " +
                         std::to_string(kFirstNs + 5 * kPeriodNs)),
            1);
}

TEST(EurocFolderGrabberTest, MissingCsvIsNotFoundAndPathSeparatorsAreMalformed) {
  radcal::testing::TempFolder temp;
  EurocFolderGrabber absent(temp.path() / "nothing");
  const Status status = absent.Open();
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.error().code, ErrorCode::kNotFound);
  EXPECT_THAT(status.error().message, HasSubstr("data.csv: no such file"));

  EurocFolder folder(temp.path() / "cam0");
  folder.WriteCsv({Line(kFirstNs, "../escape.png"), Line(-5, "a.png")});
  EurocFolderGrabber grabber(folder.path());
  ASSERT_TRUE(grabber.Open().ok());
  EXPECT_EQ(grabber.entries(), 2u);
  GrabOutcome first = grabber.Grab();
  EXPECT_EQ(first.status, GrabStatus::kMalformed);
  EXPECT_THAT(first.detail, HasSubstr("not a plain file name"));
  GrabOutcome second = grabber.Grab();
  EXPECT_EQ(second.status, GrabStatus::kMalformed);
  EXPECT_THAT(second.detail, HasSubstr("is negative"));
  EXPECT_EQ(grabber.Grab().status, GrabStatus::kEndOfStream);
}

// The folder goes away mid-run (an unmounted disk) and comes back: the capture loses it, waits
// with backoff, reopens it and continues with the first image it had not delivered.
TEST(EurocFolderGrabberTest, FolderThatVanishesAndReturnsContinuesWhereItStopped) {
  LogCapture log;
  radcal::testing::TempFolder temp;
  EurocFolder folder(temp.path() / "cam0");
  std::vector<std::string> lines;
  for (int i = 0; i < 10; ++i) {
    const std::string name = std::to_string(i) + ".png";
    lines.push_back(Line(kFirstNs + i * kPeriodNs, name));
    folder.WriteImage(name, i);
  }
  folder.WriteCsv(lines);
  CameraCaptureOptions options = OfflineOptions();
  options.queue_capacity = 1;
  auto capture = StartCapture(std::make_unique<EurocFolderGrabber>(folder.path()), options);
  ASSERT_TRUE(capture);
  std::vector<CapturedFrame> frames;
  CapturedFrame frame;
  for (int i = 0; i < 4; ++i) {
    ASSERT_EQ(capture->Next(2s, &frame), NextResult::kFrame);
    frames.push_back(frame);
  }
  // One frame in the queue and one waiting in Push(): the grab thread is blocked, so the folder can
  // be moved away between two grabs.
  ASSERT_TRUE(Eventually([&] { return capture->stats().grabbed == 6; }));
  const fs::path away = temp.path() / "cam0.unmounted";
  fs::rename(folder.path(), away);
  for (int i = 0; i < 2; ++i) {
    ASSERT_EQ(capture->Next(2s, &frame), NextResult::kFrame);
    frames.push_back(frame);
  }
  ASSERT_TRUE(Eventually([&] { return capture->stats().open_failures >= 2; }));
  EXPECT_EQ(capture->Next(20ms, &frame), NextResult::kStalled);
  EXPECT_FALSE(capture->stats().connected);
  fs::rename(away, folder.path());
  for (;;) {
    const NextResult result = capture->Next(2s, &frame);
    if (result != NextResult::kFrame) {
      EXPECT_EQ(result, NextResult::kEndOfStream);
      break;
    }
    frames.push_back(frame);
  }
  ASSERT_EQ(frames.size(), 10u);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    EXPECT_EQ(frames[i].stamp.ns(), kFirstNs + static_cast<std::int64_t>(i) * kPeriodNs);
    EXPECT_EQ(frames[i].image.at<std::uint8_t>(0, 0), i);
  }
  const CameraCaptureStats stats = capture->stats();
  EXPECT_EQ(stats.disconnects, 1u);
  EXPECT_EQ(stats.reconnects, 1u);
  EXPECT_GE(stats.open_failures, 2u);
  EXPECT_EQ(stats.missing, 0u) << "a vanished folder is a loss, not missing images";
  EXPECT_EQ(stats.stalls, 1u);
  EXPECT_EQ(log.Warnings("the image folder is gone"), 1);
  EXPECT_EQ(log.Lines("reconnected EuRoC image folder"), 1);
}

}  // namespace
}  // namespace radcal::camera_capture
