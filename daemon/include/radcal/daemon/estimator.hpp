// Estimator: the daemon's estimator thread. It takes radar frames and camera poses from their
// sources, feeds every radar's channel, ticks the channels once a second, hands due solves to the
// calibration worker and the outcomes back to the channels, and passes every resulting event to
// the daemon's event sink (the log, the state directory, the publishers).
//
// Time. Live, the daemon's time is host CLOCK_MONOTONIC, the clock every live source stamps on (or
// is mapped to). In replay the recording's own stamps are the time base: the estimator merges the
// sources in stamp order (it waits until every source that has not ended has an item, then takes
// the earliest), so radar and camera meet as they did when recorded, and ticks fall on the data's
// clock, one `tick_period` apart from the first stamp.
//
// Determinism. At replay speed `max` the same recording gives the same events, bit for bit: a
// solve started at data time t takes effect at data time t + replay_commit_delay, and the merge
// waits for the worker when the data reaches that instant. The worker still runs beside the
// ingestion (two cores work), and the delay is only the data time a solve is allowed; live and at
// a paced replay an outcome takes effect as soon as it is done.
#pragma once

#include <atomic>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "radcal/daemon/calibration_worker.hpp"
#include "radcal/daemon/radar_channel.hpp"
#include "radcal/platform/clock.hpp"
#include "radcal/sources/queued_source.hpp"

namespace radcal::daemon {

struct EstimatorOptions {
  /// Recorded inputs: merge by stamp, the data's stamps are the time base.
  bool replay = false;
  /// Replay only: playback speed (2 = twice as fast as recorded); nullopt: as fast as possible.
  std::optional<double> replay_speed;
  Duration tick_period = std::chrono::seconds(1);
  /// Replay at max speed only: the data time a solve may take (see the header comment).
  Duration replay_commit_delay = std::chrono::seconds(5);
  /// How long one wait for a source lasts before the stop flag and the commands are looked at.
  Duration poll_interval = std::chrono::milliseconds(20);
  /// A source that has delivered before and then nothing for this long (daemon time) is reported
  /// silent: logged once and counted, and logged again when it comes back.
  Duration silence_warning = std::chrono::seconds(2);
};

/// One event of one radar, as the sink receives it.
struct ChannelEvent {
  std::size_t radar = 0;
  std::string radar_name;
  online::SupervisorEvent event;
  /// The solve the event comes from; null for events of a command (approve, rollback).
  const CalibrationOutcome* outcome = nullptr;
};

/// What the estimator knows right now, for the status display (copied at every tick and after
/// every batch of commands, so that a command's effect shows at once).
struct EstimatorStatus {
  struct Radar {
    std::string name;
    online::SupervisorState state = online::SupervisorState::kUncalibrated;
    std::optional<online::CalibrationEstimate> active;
    online::CalibrationProgress progress;
    std::optional<online::ExcitationReport> excitation;
    SolveGate gate = SolveGate::kMotion;
    online::SlidingWindowCounters window;
    std::uint64_t solves_started = 0;
    std::size_t windows_accepted = 0;
    std::size_t windows_seen = 0;
    std::array<std::size_t, online::kRejectionReasonCount> rejections{};
    sources::SourceHealth source;
    bool paused = false;
    /// Stamp of the newest radar frame fed to the channel (daemon time); nullopt before one.
    std::optional<Timestamp> last_radar_frame;
    /// Times the radar fell silent (see EstimatorOptions::silence_warning).
    std::uint64_t silences = 0;
  };
  Timestamp now;
  std::vector<Radar> radars;
  sources::SourceHealth camera;
  /// Stamp of the newest camera pose fed (daemon time); nullopt before one.
  std::optional<Timestamp> last_camera_pose;
  std::uint64_t camera_silences = 0;
  /// Ticks run so far: the estimator loop's progress (the watchdog feeds on it).
  std::uint64_t ticks = 0;
  bool ended = false;
};

class Estimator {
 public:
  using EventSink = std::function<void(const ChannelEvent&)>;
  /// Called after every tick with the fresh status (for sd_notify STATUS and the watchdog).
  using TickSink = std::function<void(const EstimatorStatus&)>;

  /// One source per channel, in the same order. Every pointer must outlive the estimator.
  Estimator(EstimatorOptions options, std::vector<RadarChannel*> channels,
            std::vector<sources::RadarSource*> radar_sources,
            sources::CameraPoseSource* camera_source, CalibrationWorker* worker,
            platform::Clock* clock, EventSink on_event, TickSink on_tick = {});

  /// Runs until Stop(), or in replay until every source has ended and the last solve is applied.
  void Run();
  /// Ends Run() at its next poll (any thread, async-signal-unsafe).
  void Stop();

  /// Runs `command` on the estimator thread, between two measurements (any thread).
  void Post(std::function<void()> command);

  /// For commands run by Post only (on the estimator thread): the daemon's time now, and the
  /// sink for the events a command produces (approve, rollback), which takes them exactly as it
  /// takes the events of a solve.
  Timestamp data_time() const { return now_; }
  void EmitCommandEvent(std::size_t radar, const online::SupervisorEvent& event);

  EstimatorStatus CurrentStatus() const;
  /// Copies the state into CurrentStatus() now (estimator thread only: a command's reply is sent
  /// after this, so a status asked for after the reply shows the command's effect).
  void RefreshStatus() { PublishStatus(now_); }

  /// Measurements handed to the channels so far.
  std::uint64_t camera_poses_fed() const { return camera_poses_fed_; }
  std::uint64_t radar_frames_fed() const { return radar_frames_fed_; }

 private:
  /// Replay: the next item of every source, taken out of its queue but not yet fed.
  bool FillPendingRadar(std::size_t radar);
  bool FillPendingCamera();
  struct Silence;
  void LogRefusal(const std::string& source, online::Admission admission, Timestamp stamp);
  void NoteArrival(const std::string& source, Silence* silence,
                   const std::optional<Timestamp>& last, Timestamp stamp);
  void CheckSilence(const std::string& source, Silence* silence,
                    const std::optional<Timestamp>& last, Timestamp now);
  void FeedRadar(std::size_t radar, RadarFrame frame);
  void FeedCamera(const StampedPose& pose);
  void AdvanceTo(Timestamp now);
  void ApplyOutcome(const CalibrationOutcome& outcome, Timestamp now);
  void ApplyDueOutcomes(Timestamp now);
  void RunTick(Timestamp now);
  /// Copies what the status display shows into status_.
  EstimatorStatus PublishStatus(Timestamp now);
  void RunCommands();
  void PaceTo(Timestamp data_time);
  void RunReplay();
  void RunLive();
  void Finish();

  EstimatorOptions options_;
  std::vector<RadarChannel*> channels_;
  std::vector<sources::RadarSource*> radar_sources_;
  sources::CameraPoseSource* camera_source_;
  CalibrationWorker* worker_;
  platform::Clock* clock_;
  EventSink on_event_;
  TickSink on_tick_;

  std::atomic<bool> stop_{false};
  std::mutex commands_mutex_;
  std::deque<std::function<void()>> commands_;
  mutable std::mutex status_mutex_;
  EstimatorStatus status_;

  std::optional<Timestamp> next_tick_;
  Timestamp now_;
  std::uint64_t ticks_ = 0;
  std::uint64_t next_job_id_ = 1;
  /// The job in the worker: its commit instant in deterministic replay.
  std::optional<Timestamp> in_flight_commit_at_;
  std::optional<std::pair<Timestamp, Timestamp>> pace_origin_;  // (wall, data)
  std::uint64_t camera_poses_fed_ = 0;
  std::uint64_t radar_frames_fed_ = 0;
  std::vector<std::optional<Timestamp>> last_radar_stamp_;
  std::optional<Timestamp> last_camera_stamp_;
  /// A source's silence (see EstimatorOptions::silence_warning), tracked per source.
  struct Silence {
    bool silent = false;
    std::uint64_t count = 0;
  };
  std::vector<Silence> radar_silence_;
  Silence camera_silence_;
  /// Refusals of the sliding window logged so far, per source and kind (the first of each kind
  /// and then every 100th are logged; all are counted in the window's counters).
  std::map<std::pair<std::string, online::Admission>, std::uint64_t> refusals_logged_;
  std::vector<std::optional<RadarFrame>> radar_pending_;
  std::vector<bool> radar_ended_;
  std::optional<StampedPose> camera_pending_;
  bool camera_ended_ = false;
};

}  // namespace radcal::daemon
