#include "radcal/camera_capture/camera_capture.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <vector>

#include "camera_capture_test_support.hpp"

namespace radcal::camera_capture {
namespace {

using namespace std::chrono_literals;
using testing::AlwaysOpens;
using testing::DrainAll;
using testing::Eventually;
using testing::Frame;
using ::testing::HasSubstr;
using testing::LambdaGrabber;
using testing::LogCapture;
using testing::Outcome;
using testing::StartCapture;
using SteadyClock = std::chrono::steady_clock;

constexpr Timestamp kT0(1'000'000'000);

/// A grabber that produces `count` frames 1 ms apart in stamp, then ends.
std::unique_ptr<FrameGrabber> CountingGrabber(int count, std::atomic<int>* produced,
                                              Duration pause = Duration(0)) {
  return std::make_unique<LambdaGrabber>(AlwaysOpens, [=] {
    if (*produced >= count) return Outcome(GrabStatus::kEndOfStream, "scripted end");
    if (pause > Duration(0)) std::this_thread::sleep_for(pause);
    const int i = (*produced)++;
    return Frame(kT0 + Duration(std::chrono::milliseconds(i)), i);
  });
}

TEST(CameraCaptureTest, InvalidOptionsAreRejectedWithEveryReason) {
  CameraCaptureOptions options;
  options.queue_capacity = 0;
  options.max_backoff = 1ms;  // below initial_backoff
  options.backoff_factor = 0.5;
  std::atomic<int> produced{0};
  Result<std::unique_ptr<CameraCapture>> capture =
      CameraCapture::Start(CountingGrabber(1, &produced), options);
  ASSERT_FALSE(capture.ok());
  EXPECT_EQ(capture.error().code, ErrorCode::kInvalidArgument);
  EXPECT_THAT(capture.error().message, HasSubstr("queue_capacity"));
  EXPECT_THAT(capture.error().message, HasSubstr("max_backoff"));
  EXPECT_THAT(capture.error().message, HasSubstr("backoff_factor"));
}

// A consumer that takes nothing until the source has ended finds exactly the last
// `queue_capacity` frames: the queue always gave up the oldest.
TEST(CameraCaptureTest, FullQueueDropsTheOldestAndKeepsTheFreshest) {
  std::atomic<int> produced{0};
  CameraCaptureOptions options;
  options.queue_capacity = 4;
  options.overflow = OverflowPolicy::kDropOldest;
  auto capture = StartCapture(CountingGrabber(50, &produced), options);
  ASSERT_TRUE(capture);
  ASSERT_TRUE(Eventually([&] { return capture->stats().finished; }));
  const std::vector<CapturedFrame> frames = DrainAll(*capture);
  ASSERT_EQ(frames.size(), 4u);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    EXPECT_EQ(frames[i].sequence, 46 + i);
    EXPECT_EQ(frames[i].stamp, kT0 + Duration(std::chrono::milliseconds(46 + i)));
    EXPECT_EQ(frames[i].image.at<std::uint8_t>(0, 0), 46 + i);
  }
  const CameraCaptureStats stats = capture->stats();
  EXPECT_EQ(stats.grabbed, 50u);
  EXPECT_EQ(stats.queued, 50u);
  EXPECT_EQ(stats.dropped, 46u);
  EXPECT_EQ(stats.delivered, 4u);
  EXPECT_EQ(stats.late, 0u);
}

// A producer at 1 frame/ms against a consumer at 1 frame per 4 ms: frames are dropped, every
// frame is accounted for, the order holds and the newest frame always reaches the consumer.
TEST(CameraCaptureTest, SlowConsumerSeesOrderedFreshFramesAndEveryFrameIsCounted) {
  std::atomic<int> produced{0};
  CameraCaptureOptions options;
  options.queue_capacity = 2;
  auto capture = StartCapture(CountingGrabber(300, &produced, 1ms), options);
  ASSERT_TRUE(capture);
  std::vector<CapturedFrame> frames;
  for (;;) {
    CapturedFrame frame;
    const NextResult result = capture->Next(2s, &frame);
    if (result != NextResult::kFrame) {
      EXPECT_EQ(result, NextResult::kEndOfStream);
      break;
    }
    frames.push_back(std::move(frame));
    std::this_thread::sleep_for(4ms);
  }
  const CameraCaptureStats stats = capture->stats();
  ASSERT_FALSE(frames.empty());
  EXPECT_EQ(stats.grabbed, 300u);
  EXPECT_EQ(stats.delivered, frames.size());
  EXPECT_EQ(stats.delivered + stats.dropped, stats.queued);
  EXPECT_EQ(stats.queued, stats.grabbed);
  EXPECT_GT(stats.dropped, 0u) << "a consumer 4x slower than the source must lose frames";
  for (std::size_t i = 1; i < frames.size(); ++i) {
    EXPECT_GT(frames[i].sequence, frames[i - 1].sequence);
    EXPECT_GT(frames[i].stamp, frames[i - 1].stamp);
  }
  EXPECT_EQ(frames.back().sequence, 299u);
}

TEST(CameraCaptureTest, WaitForRoomDeliversEveryFrameToASlowConsumer) {
  std::atomic<int> produced{0};
  CameraCaptureOptions options;
  options.queue_capacity = 1;
  options.overflow = OverflowPolicy::kWaitForRoom;
  auto capture = StartCapture(CountingGrabber(40, &produced), options);
  ASSERT_TRUE(capture);
  std::vector<CapturedFrame> frames;
  CapturedFrame frame;
  while (capture->Next(2s, &frame) == NextResult::kFrame) {
    frames.push_back(frame);
    std::this_thread::sleep_for(1ms);
  }
  ASSERT_EQ(frames.size(), 40u);
  for (std::size_t i = 0; i < frames.size(); ++i) EXPECT_EQ(frames[i].sequence, i);
  EXPECT_EQ(capture->stats().dropped, 0u);
}

// A source that stops producing without failing: the consumer's waits time out, the stall is
// counted once and logged with the source's state, and its end is logged when frames return.
TEST(CameraCaptureTest, StalledSourceIsReportedOnceAndRecovers) {
  LogCapture log;
  std::mutex mutex;
  std::condition_variable resume;
  bool frozen = false;
  bool froze_once = false;
  int produced = 0;
  auto grabber = std::make_unique<LambdaGrabber>(AlwaysOpens, [&] {
    std::unique_lock lock(mutex);
    if (produced == 3 && !froze_once) frozen = froze_once = true;
    resume.wait(lock, [&] { return !frozen; });
    if (produced == 6) return Outcome(GrabStatus::kEndOfStream);
    const int i = produced++;
    return Frame(kT0 + Duration(std::chrono::milliseconds(i)), i);
  });
  CameraCaptureOptions options;
  options.overflow = OverflowPolicy::kWaitForRoom;
  auto capture = StartCapture(std::move(grabber), options);
  ASSERT_TRUE(capture);
  CapturedFrame frame;
  for (int i = 0; i < 3; ++i) ASSERT_EQ(capture->Next(2s, &frame), NextResult::kFrame);
  EXPECT_EQ(capture->Next(50ms, &frame), NextResult::kStalled);
  EXPECT_EQ(capture->Next(50ms, &frame), NextResult::kStalled);
  EXPECT_EQ(capture->stats().stalls, 1u) << "two timed-out waits are one stall";
  EXPECT_TRUE(capture->stats().connected);
  EXPECT_EQ(log.Warnings("stalled: no frame from test source"), 1);
  EXPECT_EQ(log.Warnings("connected, but the source delivers nothing"), 1);
  {
    const std::lock_guard lock(mutex);
    frozen = false;
  }
  resume.notify_all();
  ASSERT_EQ(capture->Next(2s, &frame), NextResult::kFrame);
  EXPECT_EQ(frame.sequence, 3u);
  EXPECT_EQ(log.Lines("frames again from test source after"), 1);
  EXPECT_EQ(DrainAll(*capture).size(), 2u);
  EXPECT_EQ(capture->stats().stalls, 1u);
}

// Open failures are retried with a delay that grows by the factor up to the maximum; the outage is
// logged once, not once per attempt.
TEST(CameraCaptureTest, OpenFailuresBackOffExponentiallyAndAreLoggedOnce) {
  LogCapture log;
  std::mutex mutex;
  std::vector<SteadyClock::time_point> attempts;
  std::atomic<int> produced{0};
  auto grabber = std::make_unique<LambdaGrabber>(
      [&]() -> Status {
        const std::lock_guard lock(mutex);
        attempts.push_back(SteadyClock::now());
        if (attempts.size() <= 5) return Error{ErrorCode::kNotFound, "/dev/video9: no such device"};
        return Status::Ok();
      },
      [&] {
        if (produced == 2) return Outcome(GrabStatus::kEndOfStream);
        const int i = produced++;
        return Frame(kT0 + Duration(std::chrono::milliseconds(i)), i);
      });
  CameraCaptureOptions options;
  options.overflow = OverflowPolicy::kWaitForRoom;
  options.initial_backoff = 10ms;
  options.max_backoff = 40ms;
  options.backoff_factor = 2.0;
  auto capture = StartCapture(std::move(grabber), options);
  ASSERT_TRUE(capture);
  EXPECT_EQ(DrainAll(*capture).size(), 2u);
  const CameraCaptureStats stats = capture->stats();
  EXPECT_EQ(stats.open_failures, 5u);
  EXPECT_EQ(stats.reconnects, 0u) << "the first successful open is not a reconnect";
  const std::lock_guard lock(mutex);
  ASSERT_EQ(attempts.size(), 6u);
  // Delays after failures 1..5: 10, 20, 40 (capped), 40, 40 ms. A timed wait never ends early.
  const std::vector<Duration> expected = {10ms, 20ms, 40ms, 40ms, 40ms};
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_GE(attempts[i + 1] - attempts[i], expected[i]) << "attempt " << i + 1;
  }
  EXPECT_EQ(log.Warnings("cannot open /dev/video9: no such device"), 1);
  EXPECT_EQ(log.Lines("reopen attempt"), 4);
}

// A source that is lost mid-stream is closed, reopened with backoff once it is back, and
// continues: sequence numbers and stamps go on where they stopped.
TEST(CameraCaptureTest, LostSourceIsReopenedAndTheStreamContinues) {
  LogCapture log;
  std::atomic<int> produced{0};
  std::atomic<int> opens{0};
  auto grabber = std::make_unique<LambdaGrabber>(
      [&]() -> Status {
        const int n = ++opens;
        if (n == 2 || n == 3) return Error{ErrorCode::kNotFound, "test source: gone"};
        return Status::Ok();
      },
      [&] {
        if (produced == 3 && opens == 1)
          return Outcome(GrabStatus::kLost, "test source: unplugged");
        if (produced == 6) return Outcome(GrabStatus::kEndOfStream);
        const int i = produced++;
        return Frame(kT0 + Duration(std::chrono::milliseconds(i)), i);
      });
  CameraCaptureOptions options;
  options.overflow = OverflowPolicy::kWaitForRoom;
  options.initial_backoff = 5ms;
  options.max_backoff = 20ms;
  auto capture = StartCapture(std::move(grabber), options);
  ASSERT_TRUE(capture);
  const std::vector<CapturedFrame> frames = DrainAll(*capture);
  ASSERT_EQ(frames.size(), 6u);
  for (std::size_t i = 0; i < frames.size(); ++i) EXPECT_EQ(frames[i].sequence, i);
  const CameraCaptureStats stats = capture->stats();
  EXPECT_EQ(stats.disconnects, 1u);
  EXPECT_EQ(stats.reconnects, 1u);
  EXPECT_EQ(stats.open_failures, 2u);
  EXPECT_EQ(opens.load(), 4);
  EXPECT_EQ(log.Warnings("source lost: test source: unplugged"), 1);
  EXPECT_EQ(log.Warnings("cannot open"), 0) << "the loss warning stands for the outage";
  EXPECT_EQ(log.Lines("reconnected test source"), 1);
}

TEST(CameraCaptureTest, CorruptMissingAndMalformedEntriesAreCountedLoggedAndSkipped) {
  LogCapture log;
  std::vector<GrabOutcome> script;
  script.push_back(Frame(kT0, 1));
  script.push_back(Outcome(GrabStatus::kCorrupt, "frame 2 undecodable"));
  script.push_back(Outcome(GrabStatus::kMissing, "frame 3 absent"));
  script.push_back(Outcome(GrabStatus::kMalformed, "line 5 bad"));
  script.push_back(Frame(kT0 + 1ms, 2, CV_16UC1));  // not 8-bit: corrupt
  script.push_back(Frame(kT0 + 2ms, 3));
  script.push_back(Outcome(GrabStatus::kEndOfStream));
  std::size_t next = 0;
  auto grabber =
      std::make_unique<LambdaGrabber>(AlwaysOpens, [&] { return std::move(script[next++]); });
  CameraCaptureOptions options;
  options.overflow = OverflowPolicy::kWaitForRoom;
  auto capture = StartCapture(std::move(grabber), options);
  ASSERT_TRUE(capture);
  const std::vector<CapturedFrame> frames = DrainAll(*capture);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[0].stamp, kT0);
  EXPECT_EQ(frames[1].stamp, kT0 + 2ms);
  const CameraCaptureStats stats = capture->stats();
  EXPECT_EQ(stats.corrupt, 2u);
  EXPECT_EQ(stats.missing, 1u);
  EXPECT_EQ(stats.malformed, 1u);
  EXPECT_EQ(stats.grabbed, 2u);
  EXPECT_EQ(log.Warnings("frame 2 undecodable"), 1);
  EXPECT_EQ(log.Warnings("frame 3 absent"), 1);
  EXPECT_EQ(log.Warnings("line 5 bad"), 1);
  EXPECT_EQ(log.Warnings("unsupported pixel type CV_16UC1"), 1);
}

TEST(CameraCaptureTest, DamageLoggingIsRateLimited) {
  LogCapture log;
  int produced = 0;
  auto grabber = std::make_unique<LambdaGrabber>(AlwaysOpens, [&] {
    if (produced++ == 250) return Outcome(GrabStatus::kEndOfStream);
    return Outcome(GrabStatus::kCorrupt, "broken");
  });
  CameraCaptureOptions options;
  options.log_first_n_problems = 10;
  options.log_every_nth_problem = 100;
  auto capture = StartCapture(std::move(grabber), options);
  ASSERT_TRUE(capture);
  EXPECT_TRUE(DrainAll(*capture).empty());
  EXPECT_EQ(capture->stats().corrupt, 250u);
  // Occurrences 1..10, 100 and 200.
  EXPECT_EQ(log.Warnings("broken"), 12);
}

TEST(CameraCaptureTest, StampsThatDoNotAdvanceAreLate) {
  std::vector<GrabOutcome> script;
  script.push_back(Frame(kT0 + 10ms));
  script.push_back(Frame(kT0 + 10ms));  // duplicate
  script.push_back(Frame(kT0 + 5ms));   // backwards
  script.push_back(Frame(kT0 + 20ms));
  script.push_back(Outcome(GrabStatus::kEndOfStream));
  std::size_t next = 0;
  auto grabber =
      std::make_unique<LambdaGrabber>(AlwaysOpens, [&] { return std::move(script[next++]); });
  CameraCaptureOptions options;
  options.overflow = OverflowPolicy::kWaitForRoom;
  auto capture = StartCapture(std::move(grabber), options);
  ASSERT_TRUE(capture);
  const std::vector<CapturedFrame> frames = DrainAll(*capture);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[0].stamp, kT0 + 10ms);
  EXPECT_EQ(frames[1].stamp, kT0 + 20ms);
  EXPECT_EQ(frames[1].sequence, 1u) << "late frames get no sequence number";
  EXPECT_EQ(capture->stats().late, 2u);
  EXPECT_EQ(capture->stats().grabbed, 4u);
}

// On the host clock, a frame older than max_frame_age when grabbed is late; a recording's stamps
// are not judged by age.
TEST(CameraCaptureTest, HostClockFramesOlderThanTheLimitAreLate) {
  const Timestamp now(50'000'000'000);
  for (const bool on_host_clock : {true, false}) {
    std::vector<GrabOutcome> script;
    script.push_back(Frame(now - 300ms));  // older than the limit
    script.push_back(Frame(now - 100ms));
    script.push_back(Outcome(GrabStatus::kEndOfStream));
    std::size_t next = 0;
    auto grabber = std::make_unique<LambdaGrabber>(
        AlwaysOpens, [&] { return std::move(script[next++]); }, on_host_clock);
    CameraCaptureOptions options;
    options.overflow = OverflowPolicy::kWaitForRoom;
    options.max_frame_age = 200ms;
    options.clock = [now] { return now; };
    auto capture = StartCapture(std::move(grabber), options);
    ASSERT_TRUE(capture);
    const std::vector<CapturedFrame> frames = DrainAll(*capture);
    EXPECT_EQ(frames.size(), on_host_clock ? 1u : 2u);
    EXPECT_EQ(capture->stats().late, on_host_clock ? 1u : 0u);
  }
}

TEST(CameraCaptureTest, ImagesAreNormalisedToGrayOrBgr) {
  for (const bool gray : {false, true}) {
    std::vector<GrabOutcome> script;
    script.push_back(Frame(kT0, 0, CV_8UC1));
    script.push_back(Frame(kT0 + 1ms, 0, CV_8UC3));
    script.push_back(Frame(kT0 + 2ms, 0, CV_8UC4));
    script.push_back(Outcome(GrabStatus::kEndOfStream));
    std::size_t next = 0;
    auto grabber =
        std::make_unique<LambdaGrabber>(AlwaysOpens, [&] { return std::move(script[next++]); });
    CameraCaptureOptions options;
    options.overflow = OverflowPolicy::kWaitForRoom;
    options.gray = gray;
    auto capture = StartCapture(std::move(grabber), options);
    ASSERT_TRUE(capture);
    const std::vector<CapturedFrame> frames = DrainAll(*capture);
    ASSERT_EQ(frames.size(), 3u);
    EXPECT_EQ(frames[0].image.type(), CV_8UC1);
    EXPECT_EQ(frames[1].image.type(), gray ? CV_8UC1 : CV_8UC3);
    EXPECT_EQ(frames[2].image.type(), gray ? CV_8UC1 : CV_8UC3);
  }
}

// A stop request ends a long backoff wait at once, and the consumer sees kStopped.
TEST(CameraCaptureTest, StopEndsABackoffWaitAtOnce) {
  auto grabber = std::make_unique<LambdaGrabber>(
      []() -> Status {
        return Error{ErrorCode::kNotFound, "never there"};
      },
      [] { return Outcome(GrabStatus::kLost); });
  CameraCaptureOptions options;
  options.initial_backoff = 30s;
  options.max_backoff = 30s;
  auto capture = StartCapture(std::move(grabber), options);
  ASSERT_TRUE(capture);
  ASSERT_TRUE(Eventually([&] { return capture->stats().open_failures == 1; }));
  CapturedFrame frame;
  EXPECT_EQ(capture->Next(10ms, &frame), NextResult::kStalled);
  EXPECT_FALSE(capture->stats().connected);
  const auto start = SteadyClock::now();
  capture->RequestStop();
  EXPECT_EQ(capture->Next(1s, &frame), NextResult::kStopped);
  capture.reset();  // joins the thread
  EXPECT_LT(SteadyClock::now() - start, 5s);
}

}  // namespace
}  // namespace radcal::camera_capture
