#include "radcal/daemon/daemon.hpp"

#include <spdlog/spdlog.h>

#include <mutex>
#include <utility>

#include "radcal/daemon/config_loader.hpp"
#include "radcal/daemon/control_handler.hpp"
#include "radcal/daemon/control_server.hpp"
#include "radcal/daemon/runtime_options.hpp"
#include "radcal/daemon/source_factory.hpp"
#include "radcal/daemon/state_mapping.hpp"
#include "radcal/daemon/systemd_notifier.hpp"

namespace radcal::daemon {

struct Daemon::Parts {
  explicit Parts(bool sd_notify) : notifier(sd_notify) {}

  std::optional<state::StateStore> store;
  std::vector<std::unique_ptr<RadarChannel>> channels;
  std::vector<std::unique_ptr<sources::RadarSource>> radar_sources;
  std::unique_ptr<sources::CameraPoseSource> camera_source;
  std::unique_ptr<CalibrationWorker> worker;
  platform::SteadyClock clock;
  std::unique_ptr<Estimator> estimator;
  // Set by Run, read by Stop on another thread: under control_mutex.
  std::mutex control_mutex;
  std::unique_ptr<ControlHandler> control_handler;
  std::unique_ptr<ControlServer> control_server;
  SystemdNotifier notifier;
  mutable std::mutex counters_mutex;
  DaemonCounters counters;
};

namespace {

Error ConfigErrors(const std::vector<ConfigError>& errors) {
  std::string message = "invalid configuration:";
  for (const ConfigError& error : errors) message += "\n  " + error.ToString();
  return Error{ErrorCode::kInvalidArgument, message};
}

}  // namespace

std::string StatusLine(const EstimatorStatus& status) {
  std::string line;
  for (const EstimatorStatus::Radar& radar : status.radars) {
    if (!line.empty()) line += "; ";
    line += radar.name + ": " + online::ToString(radar.state) + ", " +
            std::to_string(radar.windows_accepted) + " of " + std::to_string(radar.windows_seen) +
            " windows accepted, " + ToString(radar.gate);
  }
  return line;
}

Daemon::Daemon(DaemonConfig config)
    : config_(std::move(config)), parts_(std::make_unique<Parts>(config_.daemon.sd_notify)) {}

Daemon::~Daemon() {
  Stop();
  if (parts_) {
    for (auto& source : parts_->radar_sources) source->Stop();
    if (parts_->camera_source) parts_->camera_source->Stop();
  }
}

Status Daemon::Check(const DaemonConfig& config) {
  ValidationOptions validation;
  validation.require_recorded_inputs = true;
  if (std::vector<ConfigError> errors = ValidateDaemonConfig(config, validation); !errors.empty()) {
    return ConfigErrors(errors);
  }
  return Status::Ok();
}

Result<std::unique_ptr<Daemon>> Daemon::Create(DaemonConfig config,
                                               std::optional<ReplayInputs> replay) {
  if (replay) {
    if (replay->radar_files.size() != config.radars.size()) {
      return Error{ErrorCode::kInvalidArgument,
                   "the replay names " + std::to_string(replay->radar_files.size()) +
                       " radar recordings for " + std::to_string(config.radars.size()) +
                       " configured radars"};
    }
    for (std::size_t i = 0; i < config.radars.size(); ++i) {
      RadarConfig& radar = config.radars[i];
      radar.source = RadarSource::kReplay;
      radar.replay.file = replay->radar_files[i].string();
      if (replay->radar_format) radar.replay.format = *replay->radar_format;
    }
    if (!replay->camera_poses.empty()) {
      config.camera.source = CameraSource::kTum;
      config.camera.tum.file = replay->camera_poses.string();
    } else {
      config.camera.source = CameraSource::kEuroc;
      config.camera.euroc.folder = replay->camera_images.string();
      config.camera.intrinsics = replay->camera_intrinsics.string();
    }
  }
  if (Status checked = Check(config); !checked.ok()) return checked.error();
  // A configuration of recordings alone is a replay at its radars' pace.
  const RecordedInputs recorded = RecordedInputsOf(config);
  std::unique_ptr<Daemon> daemon(new Daemon(std::move(config)));
  daemon->replay_ = recorded == RecordedInputs::kAll;
  if (replay) {
    daemon->replay_speed_ = replay->speed;
  } else if (daemon->replay_) {
    const ReplayInput& pace = daemon->config_.radars.front().replay;
    if (pace.pace == ReplayPace::kRecorded) daemon->replay_speed_ = pace.speed;
  }
  daemon->control_socket_ = !replay || replay->control_socket;
  Parts& parts = *daemon->parts_;

  Result<state::StateStore> store = state::StateStore::Open(daemon->config_.daemon.state_dir);
  if (!store.ok()) return store.error();
  parts.store.emplace(std::move(*store));

  for (const RadarConfig& radar : daemon->config_.radars) {
    Result<RadarChannelOptions> options = ChannelOptionsOf(daemon->config_, radar);
    if (!options.ok()) return options.error();
    auto channel = std::make_unique<RadarChannel>(std::move(*options));
    Result<state::RadarState> stored = parts.store->LoadRadar(radar.name);
    if (!stored.ok()) return stored.error();
    for (const state::HistoryProblem& problem : stored->history.problems) {
      spdlog::warn("{}: history: {}{}", radar.name, problem.message,
                   problem.torn_tail ? " (an interrupted write; removed at the next event)" : "");
    }
    if (stored->active) {
      if (Status resumed = ResumeSupervisor(*stored->active, &channel->supervisor());
          !resumed.ok()) {
        return Error{resumed.error().code, "radar " + radar.name + ": cannot resume from " +
                                               parts.store->ActivePath(radar.name).string() + ": " +
                                               resumed.error().message};
      }
      spdlog::info("{}: resumed {}", radar.name, channel->supervisor().Describe());
    }
    parts.channels.push_back(std::move(channel));
  }
  return daemon;
}

const std::filesystem::path& Daemon::state_dir() const {
  return parts_->store->directory();
}

void Daemon::Stop(StopReason reason) {
  if (!stop_requested_.exchange(true) && parts_) {
    if (reason == StopReason::kReload) {
      parts_->notifier.Reloading();
    } else {
      parts_->notifier.Stopping();
    }
  }
  if (!parts_) return;
  StopControl();
  if (parts_->estimator) parts_->estimator->Stop();
}

Status Daemon::StartControl() {
  Parts& parts = *parts_;
  std::vector<RadarChannel*> channels;
  for (const auto& channel : parts.channels) channels.push_back(channel.get());
  auto handler = std::make_unique<ControlHandler>(parts.estimator.get(), std::move(channels));
  ControlServerOptions options;
  options.socket_path = std::filesystem::path(config_.daemon.runtime_dir) / "control.sock";
  Result<std::unique_ptr<ControlServer>> server = ControlServer::Start(
      options,
      [raw = handler.get()](const nlohmann::json& request) { return raw->Handle(request); });
  if (!server.ok()) {
    return Error{server.error().code, "control socket: " + server.error().message};
  }
  const std::lock_guard lock(parts.control_mutex);
  parts.control_handler = std::move(handler);
  parts.control_server = std::move(*server);
  if (stop_requested_) {
    parts.control_handler->Shutdown();
    parts.control_server->Stop();
  }
  return Status::Ok();
}

void Daemon::StopControl() {
  const std::lock_guard lock(parts_->control_mutex);
  if (parts_->control_handler) parts_->control_handler->Shutdown();
  if (parts_->control_server) parts_->control_server->Stop();
}

bool Daemon::SolveStillRunning() const {
  return parts_->worker && parts_->worker->solving();
}

EstimatorStatus Daemon::CurrentStatus() const {
  return parts_->estimator ? parts_->estimator->CurrentStatus() : EstimatorStatus{};
}

DaemonCounters Daemon::counters() const {
  const std::lock_guard lock(parts_->counters_mutex);
  return parts_->counters;
}

void Daemon::OnEvent(const ChannelEvent& event) {
  Parts& parts = *parts_;
  const online::SupervisorEvent& e = event.event;
  // Drift and rollbacks change what the vehicle's perception uses: they stand out in the journal.
  const bool notable = e.kind == online::SupervisorEventKind::kDriftSuspected ||
                       e.kind == online::SupervisorEventKind::kDriftConfirmed ||
                       e.kind == online::SupervisorEventKind::kRollback;
  spdlog::log(notable ? spdlog::level::warn : spdlog::level::info, "{}: {}", event.radar_name,
              e.Describe());
  const state::HistoryEntry entry = HistoryEntryOf(event);
  const Status appended = parts.store->AppendHistory(entry);
  const Status written = parts.store->WriteActive(
      event.radar_name, ActiveCalibrationOf(parts.channels[event.radar]->supervisor(), entry.time));
  const std::lock_guard lock(parts.counters_mutex);
  ++parts.counters.events;
  if (!appended.ok()) {
    ++parts.counters.history_write_errors;
    spdlog::error("{}: history not written: {}", event.radar_name, appended.error().ToString());
  }
  if (!written.ok()) {
    ++parts.counters.active_write_errors;
    spdlog::error("{}: active calibration not written: {}", event.radar_name,
                  written.error().ToString());
  }
}

Status Daemon::Run() {
  Parts& parts = *parts_;
  for (const RadarConfig& radar : config_.radars) {
    Result<std::unique_ptr<sources::RadarSource>> source = OpenRadarSource(config_, radar);
    if (!source.ok()) return source.error();
    spdlog::info("{}: {}", radar.name, (*source)->Health().description);
    parts.radar_sources.push_back(std::move(*source));
  }
  Result<std::unique_ptr<sources::CameraPoseSource>> camera = OpenCameraPoseSource(config_);
  if (!camera.ok()) return camera.error();
  spdlog::info("camera: {}", (*camera)->Health().description);
  parts.camera_source = std::move(*camera);

  parts.worker = std::make_unique<CalibrationWorker>(config_.daemon.worker_nice);
  EstimatorOptions options;
  options.replay = replay_;
  options.replay_speed = replay_speed_;
  options.tick_period = config_.monitor.period;
  std::vector<RadarChannel*> channels;
  std::vector<sources::RadarSource*> radar_sources;
  for (std::size_t i = 0; i < parts.channels.size(); ++i) {
    channels.push_back(parts.channels[i].get());
    radar_sources.push_back(parts.radar_sources[i].get());
  }
  parts.estimator = std::make_unique<Estimator>(
      options, channels, radar_sources, parts.camera_source.get(), parts.worker.get(), &parts.clock,
      [this](const ChannelEvent& event) { OnEvent(event); },
      [&parts](const EstimatorStatus& status) {
        parts.notifier.Progress();
        parts.notifier.Status(StatusLine(status));
      });
  if (stop_requested_) parts.estimator->Stop();
  if (control_socket_) {
    if (Status started = StartControl(); !started.ok()) return started;
  }
  // Ready once every source is open and the estimator is about to take its first measurement.
  parts.notifier.Ready();
  parts.estimator->Run();
  StopControl();
  {
    const std::lock_guard lock(parts.control_mutex);
    parts.control_server.reset();  // removes the socket
    parts.control_handler.reset();
  }
  for (auto& source : parts.radar_sources) source->Stop();
  parts.camera_source->Stop();
  return Status::Ok();
}

}  // namespace radcal::daemon
