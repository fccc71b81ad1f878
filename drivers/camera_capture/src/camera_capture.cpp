#include "radcal/camera_capture/camera_capture.hpp"

#include <spdlog/spdlog.h>

#include <cassert>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <utility>

#include "radcal/platform/backoff.hpp"
#include "radcal/platform/clock.hpp"

namespace radcal::camera_capture {
namespace {

using SteadyClock = std::chrono::steady_clock;

double Milliseconds(Duration d) {
  return static_cast<double>(d.count()) * 1e-6;
}

/// Brings an 8-bit image with 1, 3 or 4 channels to CV_8UC1 or BGR CV_8UC3; false for any other
/// type.
bool Normalise(bool gray, cv::Mat& image) {
  if (image.depth() != CV_8U) return false;
  switch (image.channels()) {
    case 1:
      return true;
    case 3:
      if (gray) cv::cvtColor(image, image, cv::COLOR_BGR2GRAY);
      return true;
    case 4:
      cv::cvtColor(image, image, gray ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGRA2BGR);
      return true;
    default:
      return false;
  }
}

}  // namespace

const char* ToString(NextResult result) {
  switch (result) {
    case NextResult::kFrame:
      return "frame";
    case NextResult::kStalled:
      return "stalled";
    case NextResult::kEndOfStream:
      return "end of stream";
    case NextResult::kStopped:
      return "stopped";
  }
  return "unknown";
}

bool CameraCaptureOptions::IsValid(std::string* error) const {
  std::string reasons;
  const auto fail = [&reasons](const std::string& why) {
    if (!reasons.empty()) reasons += "; ";
    reasons += why;
  };
  if (queue_capacity == 0) fail("queue_capacity must be >= 1");
  platform::CheckBackoff(initial_backoff, max_backoff, backoff_factor, fail);
  if (max_frame_age && *max_frame_age <= Duration(0)) fail("max_frame_age must be > 0");
  if (log_first_n_problems == 0) fail("log_first_n_problems must be >= 1");
  if (log_every_nth_problem == 0) fail("log_every_nth_problem must be >= 1");
  if (error != nullptr) *error = reasons;
  return reasons.empty();
}

Result<std::unique_ptr<CameraCapture>> CameraCapture::Start(std::unique_ptr<FrameGrabber> grabber,
                                                            CameraCaptureOptions options) {
  assert(grabber);
  std::string why;
  if (!options.IsValid(&why)) {
    return Error{ErrorCode::kInvalidArgument, "camera capture options: " + why};
  }
  return std::unique_ptr<CameraCapture>(new CameraCapture(std::move(grabber), std::move(options)));
}

CameraCapture::CameraCapture(std::unique_ptr<FrameGrabber> grabber, CameraCaptureOptions options)
    : grabber_(std::move(grabber)),
      options_(std::move(options)),
      description_(grabber_->Describe()),
      queue_(options_.queue_capacity, options_.overflow),
      backoff_(options_.initial_backoff),
      last_delivery_(SteadyClock::now()) {
  if (!options_.clock) options_.clock = platform::MonotonicNow;
  thread_ = std::jthread([this](std::stop_token stop) { Run(std::move(stop)); });
}

CameraCapture::~CameraCapture() {
  RequestStop();
  thread_.join();
  grabber_->Close();
}

void CameraCapture::RequestStop() {
  stop_requested_.store(true);
  thread_.request_stop();  // also wakes a backoff wait
  queue_.Close();          // wakes a consumer in Next() and a producer waiting for room
}

bool CameraCapture::WaitOrStop(const std::stop_token& stop, Duration delay) {
  std::unique_lock lock(wait_mutex_);
  return wait_cv_.wait_for(lock, stop, delay, [] { return false; }) || stop.stop_requested();
}

void CameraCapture::Run(std::stop_token stop) {
  while (!stop.stop_requested()) {
    if (!OpenWithBackoff(stop)) return;
    for (;;) {
      if (stop.stop_requested()) return;
      GrabOutcome outcome = grabber_->Grab();
      if (outcome.status == GrabStatus::kFrame) {
        HandleFrame(std::move(outcome));
        continue;
      }
      if (outcome.status == GrabStatus::kEndOfStream) {
        grabber_->Close();
        connected_.store(false);
        spdlog::info("camera: {}; {} frames grabbed, {} late, {} corrupt, {} missing, {} malformed",
                     outcome.detail, grabbed_.load(), late_.load(), corrupt_.load(),
                     missing_.load(), malformed_.load());
        finished_.store(true);
        queue_.Close();
        return;
      }
      if (outcome.status == GrabStatus::kLost) {
        grabber_->Close();
        connected_.store(false);
        disconnects_.fetch_add(1);
        spdlog::warn("camera: source lost: {}; reopening with backoff from {:.0f} ms to {:.0f} ms",
                     outcome.detail, Milliseconds(options_.initial_backoff),
                     Milliseconds(options_.max_backoff));
        // The warning stands for the whole outage; failed reopens are logged at debug level.
        outage_logged_ = true;
        outage_start_ = SteadyClock::now();
        outage_attempts_ = 0;
        backoff_ = options_.initial_backoff;
        // The node of an unplugged device lingers for a moment: wait before the first reopen.
        if (WaitOrStop(stop, backoff_)) return;
        break;
      }
      CountProblem(outcome.status, outcome.detail);
    }
  }
}

bool CameraCapture::OpenWithBackoff(const std::stop_token& stop) {
  for (;;) {
    if (stop.stop_requested()) return false;
    const Status opened = grabber_->Open();
    if (opened.ok()) {
      if (ever_connected_) {
        reconnects_.fetch_add(1);
        spdlog::info("camera: reconnected {} after {:.1f} s ({} failed attempts)", description_,
                     ToSeconds(SteadyClock::now() - outage_start_), outage_attempts_);
      } else {
        spdlog::info("camera: opened {}", description_);
      }
      ever_connected_ = true;
      connected_.store(true);
      outage_logged_ = false;
      outage_attempts_ = 0;
      backoff_ = options_.initial_backoff;
      return true;
    }
    open_failures_.fetch_add(1);
    ++outage_attempts_;
    if (!outage_logged_) {
      spdlog::warn("camera: cannot open {}; retrying with backoff up to {:.0f} ms",
                   opened.error().message, Milliseconds(options_.max_backoff));
      outage_logged_ = true;
      outage_start_ = SteadyClock::now();
    } else {
      spdlog::debug("camera: reopen attempt {} failed: {}", outage_attempts_,
                    opened.error().message);
    }
    if (WaitOrStop(stop, backoff_)) return false;
    backoff_ = platform::GrowBackoff(backoff_, options_.max_backoff, options_.backoff_factor);
  }
}

bool CameraCapture::ShouldLog(std::uint64_t count) const {
  return count <= options_.log_first_n_problems || count % options_.log_every_nth_problem == 0;
}

void CameraCapture::CountProblem(GrabStatus status, const std::string& detail) {
  std::atomic<std::uint64_t>* counter = &corrupt_;
  if (status == GrabStatus::kMissing) counter = &missing_;
  if (status == GrabStatus::kMalformed) counter = &malformed_;
  assert(status == GrabStatus::kCorrupt || status == GrabStatus::kMissing ||
         status == GrabStatus::kMalformed);
  const std::uint64_t count = counter->fetch_add(1) + 1;
  if (ShouldLog(count)) {
    spdlog::warn("camera: {} frame skipped ({} so far): {}", ToString(status), count, detail);
  }
}

void CameraCapture::HandleFrame(GrabOutcome&& outcome) {
  if (!Normalise(options_.gray, outcome.image)) {
    CountProblem(GrabStatus::kCorrupt, description_ + ": unsupported pixel type " +
                                           cv::typeToString(outcome.image.type()));
    return;
  }
  grabbed_.fetch_add(1);
  std::string late_reason;
  if (last_queued_stamp_ && outcome.stamp <= *last_queued_stamp_) {
    late_reason = "stamp " + std::to_string(outcome.stamp.ns()) + " ns is not after the previous " +
                  std::to_string(last_queued_stamp_->ns()) + " ns";
  } else if (options_.max_frame_age && grabber_->stamps_on_host_clock()) {
    const Duration age = options_.clock() - outcome.stamp;
    if (age > *options_.max_frame_age) {
      late_reason = "frame is " + std::to_string(std::llround(Milliseconds(age))) +
                    " ms old, more than the " +
                    std::to_string(std::llround(Milliseconds(*options_.max_frame_age))) +
                    " ms allowed";
    }
  }
  if (!late_reason.empty()) {
    const std::uint64_t count = late_.fetch_add(1) + 1;
    if (ShouldLog(count)) {
      spdlog::warn("camera: late frame dropped ({} so far): {}: {}", count, description_,
                   late_reason);
    }
    return;
  }
  CapturedFrame frame;
  frame.stamp = outcome.stamp;
  frame.stamp_source = outcome.stamp_source;
  frame.sequence = next_sequence_++;
  frame.image = std::move(outcome.image);
  last_queued_stamp_ = frame.stamp;
  // Counted before the push so that a consumer never sees more delivered than queued.
  queued_.fetch_add(1);
  if (queue_.Push(std::move(frame)) == PushResult::kClosed) queued_.fetch_sub(1);  // stopping
}

NextResult CameraCapture::Next(Duration timeout, CapturedFrame* frame) {
  assert(frame != nullptr);
  if (stop_requested_.load()) return NextResult::kStopped;
  switch (queue_.Pop(timeout, frame)) {
    case PopResult::kItem: {
      delivered_.fetch_add(1);
      const auto now = SteadyClock::now();
      if (stalled_) {
        spdlog::info("camera: frames again from {} after {:.1f} s", description_,
                     ToSeconds(now - last_delivery_));
        stalled_ = false;
      }
      last_delivery_ = now;
      return NextResult::kFrame;
    }
    case PopResult::kTimeout:
      if (!stalled_) {
        stalled_ = true;
        stalls_.fetch_add(1);
        spdlog::warn("camera: stalled: no frame from {} for {:.0f} ms ({})", description_,
                     Milliseconds(SteadyClock::now() - last_delivery_),
                     connected_.load() ? "connected, but the source delivers nothing"
                                       : "not connected, reopening with backoff");
      }
      return NextResult::kStalled;
    case PopResult::kClosed:
      break;
  }
  return stop_requested_.load() ? NextResult::kStopped : NextResult::kEndOfStream;
}

CameraCaptureStats CameraCapture::stats() const {
  CameraCaptureStats s;
  s.grabbed = grabbed_.load();
  s.queued = queued_.load();
  s.delivered = delivered_.load();
  s.dropped = queue_.dropped();
  s.late = late_.load();
  s.corrupt = corrupt_.load();
  s.missing = missing_.load();
  s.malformed = malformed_.load();
  s.disconnects = disconnects_.load();
  s.reconnects = reconnects_.load();
  s.open_failures = open_failures_.load();
  s.stalls = stalls_.load();
  s.connected = connected_.load();
  s.finished = finished_.load();
  return s;
}

}  // namespace radcal::camera_capture
