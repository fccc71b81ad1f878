#include "radcal/daemon/calibration_worker.hpp"

#include <spdlog/spdlog.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <utility>

namespace radcal::daemon {

namespace {

// Linux schedules threads as tasks: setpriority on the thread's own id sets its niceness alone.
void LowerThisThreadsPriority(int nice) {
  if (nice == 0) return;
  const auto tid = static_cast<id_t>(::syscall(SYS_gettid));
  const int current = ::getpriority(PRIO_PROCESS, tid);
  if (::setpriority(PRIO_PROCESS, tid, current + nice) != 0) {
    spdlog::warn("calibration worker: cannot lower its priority by {}: {}", nice,
                 std::strerror(errno));
  }
}

}  // namespace

CalibrationWorker::CalibrationWorker(int nice) : nice_(nice) {
  thread_ = std::thread([this] { Run(); });
}

CalibrationWorker::~CalibrationWorker() {
  {
    const std::lock_guard lock(mutex_);
    shutting_down_ = true;
  }
  cancel_ = true;
  changed_.notify_all();
  thread_.join();
}

bool CalibrationWorker::Submit(CalibrationJob job) {
  {
    const std::lock_guard lock(mutex_);
    if (job_ || running_ || outcome_ || shutting_down_) return false;
    job_ = std::move(job);
  }
  changed_.notify_all();
  return true;
}

std::optional<CalibrationOutcome> CalibrationWorker::TakeOutcome() {
  const std::lock_guard lock(mutex_);
  std::optional<CalibrationOutcome> outcome = std::move(outcome_);
  outcome_.reset();
  return outcome;
}

std::optional<CalibrationOutcome> CalibrationWorker::WaitOutcome() {
  std::unique_lock lock(mutex_);
  changed_.wait(lock, [this] { return outcome_ || (!job_ && !running_) || shutting_down_; });
  std::optional<CalibrationOutcome> outcome = std::move(outcome_);
  outcome_.reset();
  return outcome;
}

bool CalibrationWorker::busy() const {
  const std::lock_guard lock(mutex_);
  return job_ || running_ || outcome_;
}

void CalibrationWorker::RequestCancel() {
  const std::lock_guard lock(mutex_);
  if (job_) {
    job_.reset();
    jobs_cancelled_.fetch_add(1);
  }
  if (running_) cancel_ = true;
}

bool CalibrationWorker::solving() const {
  const std::lock_guard lock(mutex_);
  return running_;
}

void CalibrationWorker::Cancel() {
  std::unique_lock lock(mutex_);
  if (job_) {
    job_.reset();
    jobs_cancelled_.fetch_add(1);
  }
  if (running_) cancel_ = true;
  outcome_.reset();
  // Wait for the running solve to return, so that the next Submit starts from a clean slate.
  changed_.wait(lock, [this] { return !running_; });
  outcome_.reset();
  lock.unlock();
  changed_.notify_all();
}

void CalibrationWorker::Run() {
  LowerThisThreadsPriority(nice_);
  std::unique_lock lock(mutex_);
  while (true) {
    changed_.wait(lock, [this] { return job_ || shutting_down_; });
    if (shutting_down_) return;
    CalibrationJob job = std::move(*job_);
    job_.reset();
    running_ = true;
    cancel_ = false;
    lock.unlock();

    job.options.batch.cancel_requested = &cancel_;
    const auto start = std::chrono::steady_clock::now();
    CalibrationOutcome outcome;
    outcome.radar = job.radar;
    outcome.id = job.id;
    outcome.window_begin = job.snapshot.begin;
    outcome.window_end = job.snapshot.end;
    outcome.submitted_at = job.submitted_at;
    outcome.report =
        calib::Calibrate(job.snapshot.radar_frames, job.snapshot.camera_poses, job.options);
    outcome.options = std::move(job.options);
    outcome.options.batch.cancel_requested = nullptr;
    outcome.solve_wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

    lock.lock();
    running_ = false;
    if (cancel_) {
      jobs_cancelled_.fetch_add(1);
    } else {
      jobs_run_.fetch_add(1);
      outcome_ = std::move(outcome);
    }
    changed_.notify_all();
  }
}

}  // namespace radcal::daemon
