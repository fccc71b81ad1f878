// CalibrationWorker: the thread that runs calib::Calibrate on snapshots of a sliding window.
//
// A solve takes a second or two of CPU; the estimator thread must go on taking radar frames and
// camera poses meanwhile (a live driver never waits), so solves run here, one at a time, at a
// lower scheduling priority (a nice value, so that the readers and the estimator always win the
// CPU). The estimator submits a job when its monitor allows one and the worker is idle, and takes
// the outcome back when it is done; at most one job and one outcome are in flight.
//
// Cancel() ends a running solve early (through the pipeline's cancellation flag, which its Ceres
// iteration callbacks read); the outcome of a cancelled job is discarded. The destructor cancels
// and joins.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "radcal/calib/calibration_pipeline.hpp"
#include "radcal/core/time.hpp"
#include "radcal/online/sliding_window.hpp"

namespace radcal::daemon {

struct CalibrationJob {
  /// Which radar channel the job belongs to, and a number unique per worker.
  std::size_t radar = 0;
  std::uint64_t id = 0;
  online::WindowSnapshot snapshot;
  calib::CalibrationOptions options;
  /// The daemon time when the job was submitted.
  Timestamp submitted_at;
};

struct CalibrationOutcome {
  std::size_t radar = 0;
  std::uint64_t id = 0;
  /// The window's bounds (camera clock) and the daemon time of the submission.
  Timestamp window_begin;
  Timestamp window_end;
  Timestamp submitted_at;
  calib::CalibrationReport report;
  calib::CalibrationOptions options;
  /// Wall time of the solve [s].
  double solve_wall_s = 0.0;
};

class CalibrationWorker {
 public:
  /// `nice` is added to the worker thread's scheduling niceness (0: unchanged); a failure to set
  /// it is logged and the worker runs at the daemon's priority.
  explicit CalibrationWorker(int nice = 10);
  CalibrationWorker(const CalibrationWorker&) = delete;
  CalibrationWorker& operator=(const CalibrationWorker&) = delete;
  ~CalibrationWorker();

  /// Starts the job when the worker is idle and holds no outcome; false otherwise.
  bool Submit(CalibrationJob job);
  /// The outcome of the finished job, once.
  std::optional<CalibrationOutcome> TakeOutcome();
  /// Waits for the running job's outcome (nullopt when no job is running or held, or when the job
  /// was cancelled).
  std::optional<CalibrationOutcome> WaitOutcome();
  /// True from Submit until the outcome is taken.
  bool busy() const;
  /// Ends the running solve early and discards its outcome.
  void Cancel();
  /// Asks the running solve to end at its next check and returns at once (shutdown: the solve's
  /// outcome is not wanted, and its stage may take a while to reach a check at low priority).
  void RequestCancel();
  /// True while a solve runs on the worker's thread.
  bool solving() const;

  std::uint64_t jobs_run() const { return jobs_run_.load(); }
  std::uint64_t jobs_cancelled() const { return jobs_cancelled_.load(); }

 private:
  void Run();

  const int nice_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::optional<CalibrationJob> job_;
  std::optional<CalibrationOutcome> outcome_;
  bool running_ = false;
  bool shutting_down_ = false;
  std::atomic<bool> cancel_{false};
  std::atomic<std::uint64_t> jobs_run_{0};
  std::atomic<std::uint64_t> jobs_cancelled_{0};
  std::thread thread_;
};

}  // namespace radcal::daemon
