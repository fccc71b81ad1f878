// QueuedSource: one stream of timed measurements (radar frames, camera poses) produced on a thread
// of its own and taken by a consumer with a timeout: the one interface behind which radcald sees
// every radar (TI UART on a serial device, TI CAN / CAN-FD on SocketCAN, every recorded format)
// and every camera-pose source (frames through visual odometry or a fiducial, LCM, TUM files).
//
// A producer is a function run on the source's thread. It hands each item to Emitter::Emit, which
// puts it into a bounded queue (platform/bounded_queue.hpp): live sources drop the oldest item
// when the consumer falls behind (a driver never blocks), replays wait for room (nothing of a
// recording is lost, and an hour of log never sits in memory). The producer counts its errors by
// name, and returns when its input ends (a replay at the end of its file) or when the consumer
// asks it to stop, which it checks through Emitter::stop_requested() (and the stop signal, for a
// producer blocked in poll).
//
// The consumer calls Next(timeout): an item, nothing within the timeout (a quiet sensor), or
// kEnded once the producer has returned and every queued item was taken. Stop() ends the source at
// once from any thread: the queue is closed, the producer is told, its thread joined.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <utility>

#include "radcal/core/radar_frame.hpp"
#include "radcal/core/stamped_pose.hpp"
#include "radcal/core/time.hpp"
#include "radcal/platform/bounded_queue.hpp"
#include "radcal/platform/clock.hpp"
#include "radcal/platform/stop_signal.hpp"

namespace radcal::sources {

enum class NextResult {
  kItem,     // *item holds the next measurement
  kTimeout,  // nothing arrived within the timeout
  kEnded,    // the source is done for good (input ended, or stopped) and drained
};

/// What a source reports for the status display and the health message.
struct SourceHealth {
  /// e.g. "replay drive.log (candump)", "serial /dev/radar0 at 921600 Bd".
  std::string description;
  std::uint64_t delivered = 0;  // taken by the consumer
  std::uint64_t dropped = 0;    // pushed out of the full queue (live sources)
  std::size_t queued = 0;
  std::size_t queue_capacity = 0;
  /// Errors by name ("bad_lines", "truncated_frames", "disconnects", ...).
  std::map<std::string, std::uint64_t> errors;
  /// Host monotonic time when the consumer last took an item; nullopt before the first.
  std::optional<Timestamp> last_item_host_time;
  bool ended = false;
  /// Why the producer returned ("end of file", "stopped", or its error).
  std::string end_reason;
};

/// The producer's side of a source.
template <typename T>
class Emitter {
 public:
  /// Queues the item. False once the source is stopped: the producer should return.
  virtual bool Emit(T item) = 0;
  /// True once Stop() was called (check it between reads).
  virtual bool stop_requested() const = 0;
  /// The flag behind stop_requested(), for code that takes an atomic (replay::RadarLogOptions).
  virtual const std::atomic<bool>* stop_flag() const = 0;
  /// Readable once Stop() was called: for producers that block in poll().
  virtual const platform::StopSignal& stop_signal() const = 0;
  /// Adds `count` to the error counter `name`.
  virtual void CountError(const std::string& name, std::uint64_t count = 1) = 0;
  /// Sets an error counter to an absolute value (a driver that keeps its own counts).
  virtual void SetErrorCount(const std::string& name, std::uint64_t count) = 0;

 protected:
  ~Emitter() = default;
};

template <typename T>
class QueuedSource final : private Emitter<T> {
 public:
  /// Runs `producer` on its own thread until it returns; its return value is the end reason.
  using Producer = std::function<std::string(Emitter<T>&)>;

  /// Errors: the stop signal's (eventfd) creation.
  static Result<std::unique_ptr<QueuedSource>> Start(std::string description, std::size_t capacity,
                                                     platform::OverflowPolicy policy,
                                                     Producer producer) {
    Result<platform::StopSignal> stop = platform::StopSignal::Create();
    if (!stop.ok()) return stop.error();
    std::unique_ptr<QueuedSource> source(
        new QueuedSource(std::move(description), capacity, policy, std::move(*stop)));
    source->thread_ = std::thread([raw = source.get(), run = std::move(producer)] {
      std::string reason = run(*raw);
      raw->Finish(std::move(reason));
    });
    return source;
  }

  QueuedSource(const QueuedSource&) = delete;
  QueuedSource& operator=(const QueuedSource&) = delete;
  ~QueuedSource() { Stop(); }

  NextResult Next(Duration timeout, T* item) {
    switch (queue_.Pop(timeout, item)) {
      case platform::PopResult::kItem: {
        const std::lock_guard lock(mutex_);
        ++delivered_;
        last_item_host_time_ = platform::MonotonicNow();
        return NextResult::kItem;
      }
      case platform::PopResult::kTimeout:
        return NextResult::kTimeout;
      case platform::PopResult::kClosed:
        return NextResult::kEnded;
    }
    return NextResult::kEnded;
  }

  /// Ends the source: the producer is told, the queue closed (Next() returns what is still queued,
  /// then kEnded), the thread joined. Idempotent; any thread but the producer's.
  void Stop() {
    stop_requested_ = true;
    stop_signal_.Raise();
    queue_.Close();
    const std::lock_guard lock(join_mutex_);
    if (thread_.joinable()) thread_.join();
  }

  SourceHealth Health() const {
    SourceHealth health;
    health.description = description_;
    health.dropped = queue_.dropped();
    health.queued = queue_.size();
    health.queue_capacity = queue_.capacity();
    const std::lock_guard lock(mutex_);
    health.delivered = delivered_;
    health.errors = errors_;
    health.last_item_host_time = last_item_host_time_;
    health.ended = ended_;
    health.end_reason = end_reason_;
    return health;
  }

 private:
  QueuedSource(std::string description, std::size_t capacity, platform::OverflowPolicy policy,
               platform::StopSignal stop)
      : description_(std::move(description)),
        queue_(capacity, policy),
        stop_signal_(std::move(stop)) {}

  bool Emit(T item) override {
    return queue_.Push(std::move(item)) != platform::PushResult::kClosed;
  }
  bool stop_requested() const override { return stop_requested_.load(); }
  const std::atomic<bool>* stop_flag() const override { return &stop_requested_; }
  const platform::StopSignal& stop_signal() const override { return stop_signal_; }
  void CountError(const std::string& name, std::uint64_t count) override {
    const std::lock_guard lock(mutex_);
    errors_[name] += count;
  }
  void SetErrorCount(const std::string& name, std::uint64_t count) override {
    const std::lock_guard lock(mutex_);
    if (count > 0 || errors_.count(name) > 0) errors_[name] = count;
  }

  void Finish(std::string reason) {
    {
      const std::lock_guard lock(mutex_);
      ended_ = true;
      end_reason_ = stop_requested_ ? "stopped" : std::move(reason);
    }
    queue_.Close();  // the consumer drains what is queued, then sees kEnded
  }

  const std::string description_;
  platform::BoundedQueue<T> queue_;
  platform::StopSignal stop_signal_;
  std::atomic<bool> stop_requested_{false};
  mutable std::mutex mutex_;  // guards the counters and the end state
  std::uint64_t delivered_ = 0;
  std::map<std::string, std::uint64_t> errors_;
  std::optional<Timestamp> last_item_host_time_;
  bool ended_ = false;
  std::string end_reason_;
  std::mutex join_mutex_;
  std::thread thread_;
};

using RadarSource = QueuedSource<RadarFrame>;
using CameraPoseSource = QueuedSource<StampedPose>;

}  // namespace radcal::sources
