#include "radcal/daemon/estimator.hpp"

#include <spdlog/spdlog.h>

#include <cassert>
#include <thread>
#include <utility>

namespace radcal::daemon {

Estimator::Estimator(EstimatorOptions options, std::vector<RadarChannel*> channels,
                     std::vector<sources::RadarSource*> radar_sources,
                     sources::CameraPoseSource* camera_source, CalibrationWorker* worker,
                     platform::Clock* clock, EventSink on_event, TickSink on_tick)
    : options_(std::move(options)),
      channels_(std::move(channels)),
      radar_sources_(std::move(radar_sources)),
      camera_source_(camera_source),
      worker_(worker),
      clock_(clock),
      on_event_(std::move(on_event)),
      on_tick_(std::move(on_tick)),
      last_radar_stamp_(channels_.size()),
      radar_silence_(channels_.size()),
      radar_pending_(channels_.size()),
      radar_ended_(channels_.size(), false) {
  assert(channels_.size() == radar_sources_.size() && !channels_.empty());
  assert(camera_source_ != nullptr && worker_ != nullptr && clock_ != nullptr);
  // The radars and their resumed state are shown before the first tick.
  PublishStatus(now_);
}

void Estimator::Stop() {
  stop_ = true;
}

void Estimator::Post(std::function<void()> command) {
  const std::lock_guard lock(commands_mutex_);
  commands_.push_back(std::move(command));
}

EstimatorStatus Estimator::CurrentStatus() const {
  const std::lock_guard lock(status_mutex_);
  return status_;
}

void Estimator::EmitCommandEvent(std::size_t radar, const online::SupervisorEvent& event) {
  assert(radar < channels_.size());
  on_event_(ChannelEvent{radar, channels_[radar]->name(), event, nullptr});
}

void Estimator::RunCommands() {
  std::deque<std::function<void()>> commands;
  {
    const std::lock_guard lock(commands_mutex_);
    commands.swap(commands_);
  }
  for (auto& command : commands) command();
  if (!commands.empty()) PublishStatus(now_);
}

void Estimator::LogRefusal(const std::string& source, online::Admission admission,
                           Timestamp stamp) {
  if (admission == online::Admission::kAccepted) return;
  const std::uint64_t n = ++refusals_logged_[{source, admission}];
  if (n == 1 || n % 100 == 0) {
    spdlog::warn("{}: sample at {:.3f} s refused by the window: {} ({} so far)", source,
                 stamp.seconds(), online::ToString(admission), n);
  }
}

void Estimator::NoteArrival(const std::string& source, Silence* silence,
                            const std::optional<Timestamp>& last, Timestamp stamp) {
  if (!silence->silent) return;
  silence->silent = false;
  spdlog::info("{}: data again after {:.1f} s of silence", source,
               last ? ToSeconds(stamp - *last) : 0.0);
}

void Estimator::CheckSilence(const std::string& source, Silence* silence,
                             const std::optional<Timestamp>& last, Timestamp now) {
  if (silence->silent || !last || now - *last < options_.silence_warning) return;
  silence->silent = true;
  ++silence->count;
  spdlog::warn("{}: nothing for {:.1f} s (silence {} so far); calibration waits for data", source,
               ToSeconds(now - *last), silence->count);
}

void Estimator::FeedRadar(std::size_t radar, RadarFrame frame) {
  ++radar_frames_fed_;
  const Timestamp stamp = frame.stamp;
  NoteArrival(channels_[radar]->name() + " radar", &radar_silence_[radar], last_radar_stamp_[radar],
              stamp);
  last_radar_stamp_[radar] = stamp;
  LogRefusal(channels_[radar]->name() + " radar", channels_[radar]->AddRadarFrame(std::move(frame)),
             stamp);
}

void Estimator::FeedCamera(const StampedPose& pose) {
  ++camera_poses_fed_;
  NoteArrival("camera", &camera_silence_, last_camera_stamp_, pose.stamp);
  last_camera_stamp_ = pose.stamp;
  // Every channel judges the pose alike (one camera); the first one's verdict is logged.
  std::optional<online::Admission> admission;
  for (RadarChannel* channel : channels_) {
    const online::Admission a = channel->AddCameraPose(pose);
    if (!admission) admission = a;
  }
  if (admission) LogRefusal("camera", *admission, pose.stamp);
}

bool Estimator::FillPendingRadar(std::size_t radar) {
  while (!radar_pending_[radar] && !radar_ended_[radar] && !stop_) {
    RadarFrame frame;
    switch (radar_sources_[radar]->Next(options_.poll_interval, &frame)) {
      case sources::NextResult::kItem:
        radar_pending_[radar] = std::move(frame);
        break;
      case sources::NextResult::kTimeout:
        RunCommands();
        break;
      case sources::NextResult::kEnded:
        radar_ended_[radar] = true;
        break;
    }
  }
  return radar_pending_[radar].has_value();
}

bool Estimator::FillPendingCamera() {
  while (!camera_pending_ && !camera_ended_ && !stop_) {
    StampedPose pose;
    switch (camera_source_->Next(options_.poll_interval, &pose)) {
      case sources::NextResult::kItem:
        camera_pending_ = std::move(pose);
        break;
      case sources::NextResult::kTimeout:
        RunCommands();
        break;
      case sources::NextResult::kEnded:
        camera_ended_ = true;
        break;
    }
  }
  return camera_pending_.has_value();
}

void Estimator::PaceTo(Timestamp data_time) {
  if (!options_.replay_speed) return;
  if (!pace_origin_) pace_origin_.emplace(clock_->Now(), data_time);
  const double due_s = ToSeconds(data_time - pace_origin_->second) / *options_.replay_speed;
  if (due_s > 0) clock_->SleepUntil(pace_origin_->first + DurationFromSeconds(due_s));
}

void Estimator::ApplyOutcome(const CalibrationOutcome& outcome, Timestamp now) {
  RadarChannel& channel = *channels_[outcome.radar];
  for (const online::SupervisorEvent& event : channel.OnOutcome(outcome, now)) {
    on_event_(ChannelEvent{outcome.radar, channel.name(), event, &outcome});
  }
}

void Estimator::ApplyDueOutcomes(Timestamp now) {
  const bool deterministic = options_.replay && !options_.replay_speed;
  if (deterministic) {
    // The outcome takes effect exactly at its commit instant: wait for the worker if it is not
    // done when the data gets there.
    if (in_flight_commit_at_ && *in_flight_commit_at_ <= now) {
      const Timestamp commit_at = *in_flight_commit_at_;
      in_flight_commit_at_.reset();
      if (std::optional<CalibrationOutcome> outcome = worker_->WaitOutcome()) {
        ApplyOutcome(*outcome, commit_at);
      }
    }
    return;
  }
  if (std::optional<CalibrationOutcome> outcome = worker_->TakeOutcome()) {
    in_flight_commit_at_.reset();
    ApplyOutcome(*outcome, now);
  }
}

void Estimator::RunTick(Timestamp now) {
  ApplyDueOutcomes(now);
  // One worker for every radar: the channels take turns, starting after the last one served.
  const std::size_t n = channels_.size();
  const std::size_t first = static_cast<std::size_t>(ticks_ % n);
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t radar = (first + k) % n;
    const bool idle = !in_flight_commit_at_ && !worker_->busy();
    std::optional<CalibrationJob> job = channels_[radar]->Tick(now, idle, next_job_id_);
    if (!job) continue;
    ++next_job_id_;
    job->radar = radar;
    spdlog::debug("{}: solving the window [{:.3f}, {:.3f}] s", channels_[radar]->name(),
                  job->snapshot.begin.seconds(), job->snapshot.end.seconds());
    if (worker_->Submit(std::move(*job))) in_flight_commit_at_ = now + options_.replay_commit_delay;
  }
  for (std::size_t radar = 0; radar < channels_.size(); ++radar) {
    CheckSilence(channels_[radar]->name() + " radar", &radar_silence_[radar],
                 last_radar_stamp_[radar], now);
  }
  CheckSilence("camera", &camera_silence_, last_camera_stamp_, now);
  ++ticks_;
  const EstimatorStatus status = PublishStatus(now);
  if (on_tick_) on_tick_(status);
}

EstimatorStatus Estimator::PublishStatus(Timestamp now) {
  EstimatorStatus status;
  status.now = now;
  status.ticks = ticks_;
  status.camera = camera_source_->Health();
  status.last_camera_pose = last_camera_stamp_;
  status.camera_silences = camera_silence_.count;
  for (std::size_t radar = 0; radar < channels_.size(); ++radar) {
    const RadarChannel& channel = *channels_[radar];
    EstimatorStatus::Radar entry;
    entry.name = channel.name();
    entry.state = channel.supervisor().state();
    if (const online::CalibrationEstimate* active = channel.supervisor().active()) {
      entry.active = *active;
    }
    entry.progress = channel.supervisor().Progress();
    entry.excitation = channel.last_report();
    entry.gate = channel.last_gate();
    entry.window = channel.window().counters();
    entry.solves_started = channel.solves_started();
    entry.windows_accepted = channel.supervisor().windows_accepted();
    entry.windows_seen = channel.supervisor().windows_seen();
    entry.rejections = channel.supervisor().rejections();
    entry.source = radar_sources_[radar]->Health();
    entry.paused = channel.paused();
    entry.last_radar_frame = last_radar_stamp_[radar];
    entry.silences = radar_silence_[radar].count;
    status.radars.push_back(std::move(entry));
  }
  const std::lock_guard lock(status_mutex_);
  status_ = status;
  return status;
}

void Estimator::AdvanceTo(Timestamp now) {
  if (!next_tick_) next_tick_ = now + options_.tick_period;
  while (*next_tick_ <= now && !stop_) {
    RunTick(*next_tick_);
    *next_tick_ += options_.tick_period;
  }
  if (now > now_) now_ = now;
}

void Estimator::RunReplay() {
  while (!stop_) {
    RunCommands();
    // The earliest of the items every source has ready; a source that has not ended is waited
    // for, so that nothing is fed out of order.
    std::optional<std::size_t> earliest_radar;
    for (std::size_t radar = 0; radar < channels_.size(); ++radar) {
      if (!FillPendingRadar(radar)) continue;
      if (!earliest_radar ||
          radar_pending_[radar]->stamp < radar_pending_[*earliest_radar]->stamp) {
        earliest_radar = radar;
      }
    }
    const bool camera_ready = FillPendingCamera();
    if (stop_) break;
    const bool camera_first =
        camera_ready &&
        (!earliest_radar || camera_pending_->stamp <= radar_pending_[*earliest_radar]->stamp);
    if (camera_first) {
      const Timestamp stamp = camera_pending_->stamp;
      PaceTo(stamp);
      AdvanceTo(stamp);
      FeedCamera(*camera_pending_);
      camera_pending_.reset();
    } else if (earliest_radar) {
      const Timestamp stamp = radar_pending_[*earliest_radar]->stamp;
      PaceTo(stamp);
      AdvanceTo(stamp);
      FeedRadar(*earliest_radar, std::move(*radar_pending_[*earliest_radar]));
      radar_pending_[*earliest_radar].reset();
    } else {
      break;  // every source has ended
    }
  }
}

void Estimator::RunLive() {
  while (!stop_) {
    RunCommands();
    bool any = false;
    for (std::size_t radar = 0; radar < channels_.size(); ++radar) {
      RadarFrame frame;
      while (radar_sources_[radar]->Next(Duration(0), &frame) == sources::NextResult::kItem) {
        FeedRadar(radar, std::move(frame));
        any = true;
      }
    }
    StampedPose pose;
    while (camera_source_->Next(Duration(0), &pose) == sources::NextResult::kItem) {
      FeedCamera(pose);
      any = true;
    }
    AdvanceTo(clock_->Now());
    if (!any) {
      // Nothing queued: wait on the camera (the busiest source) for at most a poll interval.
      if (camera_source_->Next(options_.poll_interval, &pose) == sources::NextResult::kItem) {
        FeedCamera(pose);
      } else {
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
      }
    }
  }
}

void Estimator::Finish() {
  if (stop_) {
    // The daemon is stopping: a running solve is told to end, not waited for (see
    // Daemon::SolveStillRunning).
    worker_->RequestCancel();
    return;
  }
  // The end of a recording: the last solve still counts, at the instant it would have taken
  // effect.
  if (std::optional<CalibrationOutcome> outcome = worker_->WaitOutcome()) {
    const Timestamp at =
        in_flight_commit_at_ && !options_.replay_speed ? *in_flight_commit_at_ : now_;
    ApplyOutcome(*outcome, at);
  }
  in_flight_commit_at_.reset();
}

void Estimator::Run() {
  if (options_.replay) {
    RunReplay();
  } else {
    RunLive();
  }
  Finish();
  const std::lock_guard lock(status_mutex_);
  status_.ended = true;
}

}  // namespace radcal::daemon
