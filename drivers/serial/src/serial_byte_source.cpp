#include "radcal/serial/serial_byte_source.hpp"

#include <spdlog/spdlog.h>
#include <time.h>

#include <cassert>
#include <cmath>
#include <utility>

#include "radcal/platform/backoff.hpp"
#include "radcal/platform/ppoll_timeout.hpp"

namespace radcal::serial {
namespace {

using SteadyClock = std::chrono::steady_clock;

double Milliseconds(Duration d) {
  return static_cast<double>(d.count()) * 1e-6;
}

}  // namespace

bool SerialByteSourceOptions::IsValid(std::string* error) const {
  std::string reasons;
  const auto fail = [&reasons](const std::string& why) {
    if (!reasons.empty()) reasons += "; ";
    reasons += why;
  };
  if (device_path.empty()) fail("device_path is empty");
  std::string port_error;
  if (!port.IsValid(&port_error)) fail(port_error);
  platform::CheckBackoff(initial_backoff, max_backoff, backoff_factor, fail);
  if (read_buffer_bytes == 0) fail("read_buffer_bytes must be > 0");
  if (error != nullptr) *error = reasons;
  return reasons.empty();
}

const char* ToString(SourceEvent event) {
  switch (event) {
    case SourceEvent::kData:
      return "data";
    case SourceEvent::kConnected:
      return "connected";
    case SourceEvent::kDisconnected:
      return "disconnected";
    case SourceEvent::kTimeout:
      return "timeout";
    case SourceEvent::kStopped:
      return "stopped";
  }
  return "unknown";
}

Result<std::unique_ptr<SerialByteSource>> SerialByteSource::Create(SerialByteSourceOptions options,
                                                                   Sink sink, Clock clock) {
  assert(sink && clock);
  std::string why;
  if (!options.IsValid(&why)) {
    return Error{ErrorCode::kInvalidArgument, "serial source options: " + why};
  }
  Result<platform::StopSignal> stop = platform::StopSignal::Create();
  if (!stop) return stop.error();
  return std::unique_ptr<SerialByteSource>(new SerialByteSource(
      std::move(options), std::move(sink), std::move(clock), std::move(stop).value()));
}

SerialByteSource::SerialByteSource(SerialByteSourceOptions options, Sink sink, Clock clock,
                                   platform::StopSignal stop)
    : options_(std::move(options)),
      sink_(std::move(sink)),
      clock_(std::move(clock)),
      stop_(std::move(stop)),
      buffer_(options_.read_buffer_bytes),
      backoff_(options_.initial_backoff),
      next_attempt_(SteadyClock::time_point::min()),  // the first Poll() opens at once
      outage_start_(SteadyClock::now()) {}

SerialByteSource::~SerialByteSource() = default;

SourceEvent SerialByteSource::Poll(Duration timeout) {
  assert(timeout >= Duration(0));
  const auto deadline = platform::DeadlineAfter(timeout);
  // Each pass either returns or sleeps until the next open attempt or the deadline, whichever
  // comes first, so the loop ends by the deadline.
  for (;;) {
    if (stop_.raised()) return SourceEvent::kStopped;
    if (port_) return PollConnected(deadline);
    const auto now = SteadyClock::now();
    if (now >= next_attempt_) {
      if (TryOpen()) return SourceEvent::kConnected;
      continue;  // next_attempt_ now lies one backoff ahead
    }
    if (now >= deadline) return SourceEvent::kTimeout;
    if (stop_.WaitFor(std::min(next_attempt_, deadline) - now)) return SourceEvent::kStopped;
  }
}

SourceEvent SerialByteSource::PollConnected(SteadyClock::time_point deadline) {
  for (;;) {
    const Duration left = std::max<Duration>(deadline - SteadyClock::now(), Duration(0));
    Result<WaitResult> waited = port_->Wait(left, &stop_);
    if (!waited) return HandleLoss(waited.error());
    if (*waited == WaitResult::kStopped) return SourceEvent::kStopped;
    if (*waited == WaitResult::kTimeout) {
      if (options_.watch_device_path) {
        Status still_there = port_->CheckPathStillNamesDevice();
        if (!still_there) return HandleLoss(still_there.error());
      }
      return SourceEvent::kTimeout;
    }
    // Stamp before the read: every byte it returns had arrived by now.
    const Timestamp arrival = clock_();
    Result<std::size_t> read = port_->ReadAvailable(buffer_);
    if (!read) return HandleLoss(read.error());
    if (*read == 0) {
      // Readable yet nothing to read: the bytes went to a concurrent reader. Wait again.
      if (SteadyClock::now() >= deadline) return SourceEvent::kTimeout;
      continue;
    }
    bytes_.fetch_add(*read, std::memory_order_relaxed);
    chunks_.fetch_add(1, std::memory_order_relaxed);
    sink_(arrival, std::span<const std::uint8_t>(buffer_.data(), *read));
    return SourceEvent::kData;
  }
}

SourceEvent SerialByteSource::HandleLoss(Error error) {
  port_.reset();
  connected_.store(false, std::memory_order_relaxed);
  disconnects_.fetch_add(1, std::memory_order_relaxed);
  spdlog::warn("serial: device lost: {}; reopening with backoff from {:.0f} ms to {:.0f} ms",
               error.message, Milliseconds(options_.initial_backoff),
               Milliseconds(options_.max_backoff));
  last_error_ = std::move(error);
  // The warning above stands for the whole outage; failed reopens are logged at debug level.
  outage_logged_ = true;
  outage_start_ = SteadyClock::now();
  outage_attempts_ = 0;
  backoff_ = options_.initial_backoff;
  next_attempt_ = outage_start_ + backoff_;
  return SourceEvent::kDisconnected;
}

bool SerialByteSource::TryOpen() {
  Result<SerialPort> opened = SerialPort::Open(options_.device_path, options_.port);
  const auto now = SteadyClock::now();
  if (!opened) {
    open_failures_.fetch_add(1, std::memory_order_relaxed);
    ++outage_attempts_;
    if (!outage_logged_) {
      spdlog::warn("serial: cannot open {}; retrying with backoff up to {:.0f} ms",
                   opened.error().message, Milliseconds(options_.max_backoff));
      outage_logged_ = true;
    } else {
      spdlog::debug("serial: reopen attempt {} failed: {}", outage_attempts_,
                    opened.error().message);
    }
    last_error_ = opened.error();
    next_attempt_ = now + backoff_;
    backoff_ = platform::GrowBackoff(backoff_, options_.max_backoff, options_.backoff_factor);
    return false;
  }
  if (ever_connected_) {
    reconnects_.fetch_add(1, std::memory_order_relaxed);
    spdlog::info("serial: reconnected {} after {:.1f} s ({} failed attempts)", options_.device_path,
                 ToSeconds(now - outage_start_), outage_attempts_);
  } else {
    spdlog::info("serial: opened {} at {} baud", options_.device_path, opened->baud_rate());
  }
  port_.emplace(std::move(opened).value());
  ever_connected_ = true;
  connected_.store(true, std::memory_order_relaxed);
  outage_logged_ = false;
  outage_attempts_ = 0;
  backoff_ = options_.initial_backoff;
  last_error_.reset();
  return true;
}

void SerialByteSource::Run(Duration poll_timeout) {
  while (Poll(poll_timeout) != SourceEvent::kStopped) {
  }
}

SerialByteSourceStats SerialByteSource::stats() const {
  SerialByteSourceStats s;
  s.bytes = bytes_.load(std::memory_order_relaxed);
  s.chunks = chunks_.load(std::memory_order_relaxed);
  s.disconnects = disconnects_.load(std::memory_order_relaxed);
  s.reconnects = reconnects_.load(std::memory_order_relaxed);
  s.open_failures = open_failures_.load(std::memory_order_relaxed);
  s.connected = connected_.load(std::memory_order_relaxed);
  return s;
}

}  // namespace radcal::serial
