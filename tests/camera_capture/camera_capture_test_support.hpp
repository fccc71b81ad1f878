// Test doubles and helpers shared by the camera capture tests.
#pragma once

#include <gtest/gtest.h>
#include <spdlog/sinks/ringbuffer_sink.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "radcal/camera_capture/camera_capture.hpp"
#include "radcal/camera_capture/frame_grabber.hpp"

namespace radcal::camera_capture::testing {

/// Routes spdlog's default logger into a ring buffer for the lifetime of the object.
class LogCapture {
 public:
  LogCapture() : sink_(std::make_shared<spdlog::sinks::ringbuffer_sink_mt>(1000)) {
    previous_ = spdlog::default_logger();
    auto logger = std::make_shared<spdlog::logger>("capture", sink_);
    logger->set_level(spdlog::level::debug);
    spdlog::set_default_logger(logger);
  }
  ~LogCapture() { spdlog::set_default_logger(previous_); }
  LogCapture(const LogCapture&) = delete;
  LogCapture& operator=(const LogCapture&) = delete;

  /// Lines at warning level or above that contain `text`.
  int Warnings(const std::string& text) const { return Count(text, spdlog::level::warn); }
  /// Lines at any level that contain `text`.
  int Lines(const std::string& text) const { return Count(text, spdlog::level::trace); }
  std::string All() const {
    std::string all;
    for (const auto& line : sink_->last_formatted()) all += line;
    return all;
  }

 private:
  int Count(const std::string& text, spdlog::level::level_enum at_least) const {
    int n = 0;
    for (const auto& message : sink_->last_raw()) {
      if (message.level >= at_least &&
          std::string(message.payload.data(), message.payload.size()).find(text) !=
              std::string::npos) {
        ++n;
      }
    }
    return n;
  }

  std::shared_ptr<spdlog::sinks::ringbuffer_sink_mt> sink_;
  std::shared_ptr<spdlog::logger> previous_;
};

/// A grabber made of two functions, called on the capture thread.
class LambdaGrabber final : public FrameGrabber {
 public:
  LambdaGrabber(std::function<Status()> open, std::function<GrabOutcome()> grab,
                bool on_host_clock = false)
      : open_(std::move(open)), grab_(std::move(grab)), on_host_clock_(on_host_clock) {}

  std::string Describe() const override { return "test source"; }
  bool stamps_on_host_clock() const override { return on_host_clock_; }
  Status Open() override { return open_(); }
  void Close() override {}
  GrabOutcome Grab() override { return grab_(); }

 private:
  std::function<Status()> open_;
  std::function<GrabOutcome()> grab_;
  bool on_host_clock_;
};

inline Status AlwaysOpens() {
  return Status::Ok();
}

inline GrabOutcome Frame(Timestamp stamp, int value = 0, int type = CV_8UC1) {
  GrabOutcome outcome;
  outcome.status = GrabStatus::kFrame;
  outcome.image = cv::Mat(4, 6, type, cv::Scalar::all(value));
  outcome.stamp = stamp;
  outcome.stamp_source = StampSource::kDriver;
  return outcome;
}

inline GrabOutcome Outcome(GrabStatus status, std::string detail = "scripted") {
  GrabOutcome outcome;
  outcome.status = status;
  outcome.detail = std::move(detail);
  return outcome;
}

inline std::unique_ptr<CameraCapture> StartCapture(std::unique_ptr<FrameGrabber> grabber,
                                                   CameraCaptureOptions options) {
  Result<std::unique_ptr<CameraCapture>> capture =
      CameraCapture::Start(std::move(grabber), std::move(options));
  EXPECT_TRUE(capture.ok()) << capture.error().ToString();
  return capture.ok() ? std::move(capture).value() : nullptr;
}

/// Calls Next() until the end of the stream (or 20 s), returning every frame.
inline std::vector<CapturedFrame> DrainAll(CameraCapture& capture) {
  std::vector<CapturedFrame> frames;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (std::chrono::steady_clock::now() < deadline) {
    CapturedFrame frame;
    const NextResult result = capture.Next(std::chrono::milliseconds(100), &frame);
    if (result == NextResult::kFrame) frames.push_back(std::move(frame));
    if (result == NextResult::kEndOfStream || result == NextResult::kStopped) break;
  }
  return frames;
}

/// Polls `condition` every millisecond for up to 10 s; true once it held.
inline bool Eventually(const std::function<bool()>& condition) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (std::chrono::steady_clock::now() < deadline) {
    if (condition()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return condition();
}

}  // namespace radcal::camera_capture::testing
