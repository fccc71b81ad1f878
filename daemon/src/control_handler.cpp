#include "radcal/daemon/control_handler.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cassert>
#include <condition_variable>
#include <mutex>
#include <numbers>
#include <string>
#include <utility>

#include "radcal/geometry/so3.hpp"

namespace radcal::daemon {

namespace {

using nlohmann::json;

constexpr double kDegPerRad = 180.0 / std::numbers::pi;

json ErrorReply(const std::string& message) {
  return json{{"ok", false}, {"error", message}};
}

json Vector(const Eigen::Vector3d& v, double factor = 1.0) {
  return json::array({v.x() * factor, v.y() * factor, v.z() * factor});
}

json Age(Timestamp now, const std::optional<Timestamp>& stamp) {
  if (!stamp) return nullptr;
  return std::max(0.0, ToSeconds(now - *stamp));
}

json SourceJson(const sources::SourceHealth& health) {
  json errors = json::object();
  for (const auto& [name, count] : health.errors) errors[name] = count;
  return json{{"description", health.description},
              {"delivered", health.delivered},
              {"dropped", health.dropped},
              {"queued", health.queued},
              {"queue_capacity", health.queue_capacity},
              {"errors", errors},
              {"ended", health.ended},
              {"end_reason", health.end_reason}};
}

json CountersJson(const online::SourceCounters& counters) {
  return json{{"accepted", counters.accepted},
              {"refused_non_finite", counters.refused_non_finite},
              {"refused_out_of_order", counters.refused_out_of_order},
              {"refused_ahead_of_clock", counters.refused_ahead_of_clock},
              {"refused_non_unit_quaternion", counters.refused_non_unit_quaternion},
              {"dropped_by_cap", counters.dropped_by_cap},
              {"trimmed", counters.trimmed}};
}

json ActiveJson(const online::CalibrationEstimate& active) {
  const online::Tangent sigma = active.Stddev();
  const Eigen::Vector3d rotation = geometry::LogSO3<double>(active.T_cr.R);
  json held = json::array();
  for (const calib::HeldDirection& direction : active.held_directions) {
    const bool rotation_axis = direction.kind == calib::HeldDirection::Kind::kRotation;
    held.push_back({{"kind", rotation_axis ? "rotation" : "translation"},
                    {"direction_c", Vector(direction.direction_c)}});
  }
  return json{
      {"rotation_vector_deg", Vector(rotation, kDegPerRad)},
      {"rotation_3sigma_deg", Vector(sigma.head<3>(), 3.0 * kDegPerRad)},
      {"translation_m", Vector(active.T_cr.t)},
      {"translation_3sigma_m", Vector(sigma.segment<3>(3), 3.0)},
      {"time_offset_s", active.time_offset_s},
      {"time_offset_3sigma_s", 3.0 * sigma(6)},
      {"scale", active.scale},
      {"scale_3sigma", 3.0 * std::sqrt(std::max(0.0, active.scale_variance))},
      {"scale_estimated", active.scale_estimated},
      {"held_directions", held},
      {"window",
       {{"begin_s", active.window_begin.seconds()}, {"end_s", active.window_end.seconds()}}}};
}

json GroupJson(const online::GroupProgress& progress, double to_display, const char* unit,
               const online::ExcitationReport* report, online::ParameterGroup group) {
  json out{{"status", online::ToString(progress.status)},
           {"bound_3sigma", progress.bound_3sigma * to_display},
           {"unit", unit},
           {"progress", progress.progress}};
  if (report != nullptr) {
    const online::GroupExcitation& excitation = report->group(group);
    out["motion_shown"] = excitation.shown;
    out["motion_required"] = excitation.required;
    out["motion_needed"] = excitation.needed;
  } else {
    out["motion_shown"] = nullptr;
    out["motion_required"] = nullptr;
    out["motion_needed"] = nullptr;
  }
  return out;
}

json RadarJson(const EstimatorStatus::Radar& radar, Timestamp now) {
  const online::ExcitationReport* report = radar.excitation ? &*radar.excitation : nullptr;
  using online::ParameterGroup;
  json groups{
      {"rotation",
       GroupJson(radar.progress.rotation, kDegPerRad, "deg", report, ParameterGroup::kRotation)},
      {"translation",
       GroupJson(radar.progress.translation, 1.0, "m", report, ParameterGroup::kTranslation)},
      {"time_offset",
       GroupJson(radar.progress.time_offset, 1.0, "s", report, ParameterGroup::kTimeOffset)},
      {"scale", GroupJson(radar.progress.scale, 1.0, "", report, ParameterGroup::kScale)}};
  json rejections = json::object();
  for (int reason = 1; reason < online::kRejectionReasonCount; ++reason) {
    const std::size_t count = radar.rejections[static_cast<std::size_t>(reason)];
    if (count > 0)
      rejections[online::ToString(static_cast<online::RejectionReason>(reason))] = count;
  }
  const online::SlidingWindowCounters& window = radar.window;
  json counters{{"windows_seen", radar.windows_seen},
                {"windows_accepted", radar.windows_accepted},
                {"solves_started", radar.solves_started},
                {"rejections", rejections},
                {"window",
                 {{"radar", CountersJson(window.radar)},
                  {"camera", CountersJson(window.camera)},
                  {"radar_points_dropped_by_cap", window.radar_points_dropped_by_cap},
                  {"spline_pieces_started", window.spline_pieces_started},
                  {"spline_pieces_dropped_by_cap", window.spline_pieces_dropped_by_cap},
                  {"poses_skipped_by_spline", window.poses_skipped_by_spline}}},
                {"source", SourceJson(radar.source)},
                {"silences", radar.silences}};
  return json{{"name", radar.name},
              {"state", online::ToString(radar.state)},
              {"paused", radar.paused},
              {"solve_gate", ToString(radar.gate)},
              {"active", radar.active ? ActiveJson(*radar.active) : json(nullptr)},
              {"groups", groups},
              {"ready", report != nullptr && report->ready},
              {"motion_needed", report != nullptr ? json(report->needed) : json::array()},
              {"counters", counters},
              {"last_radar_frame_age_s", Age(now, radar.last_radar_frame)}};
}

// The reply of one command on one radar, on the estimator thread.
json ApplyCommand(const std::string& command, const json& request, std::size_t radar,
                  RadarChannel* channel, Estimator* estimator) {
  json out{{"name", channel->name()}};
  online::CalibrationSupervisor& supervisor = channel->supervisor();
  const auto refuse = [&](const Error& error) {
    out["ok"] = false;
    out["error"] = channel->name() + ": " + command + ": " + error.message;
  };
  out["ok"] = true;
  if (command == "recalibrate") {
    channel->RequestSolve();
  } else if (command == "pause") {
    channel->Pause();
  } else if (command == "resume") {
    channel->Resume();
  } else if (command == "approve" || command == "reject" || command == "rollback") {
    const Timestamp now = estimator->data_time();
    Result<online::SupervisorEvent> event =
        command == "approve"  ? supervisor.Approve(now)
        : command == "reject" ? supervisor.Reject(now)
                              : supervisor.Rollback(request.at("n").get<std::size_t>(), now);
    if (event.ok()) {
      out["event"] = event->Describe();
      estimator->EmitCommandEvent(radar, *event);
    } else {
      refuse(event.error());
    }
  } else {
    assert(false && "commands are checked before they are posted");
  }
  out["state"] = online::ToString(supervisor.state());
  out["paused"] = channel->paused();
  return out;
}

bool IsCommand(const std::string& command) {
  for (const char* known : {"recalibrate", "approve", "reject", "rollback", "pause", "resume"}) {
    if (command == known) return true;
  }
  return false;
}

}  // namespace

json StatusJson(const EstimatorStatus& status) {
  json radars = json::array();
  for (const EstimatorStatus::Radar& radar : status.radars) {
    radars.push_back(RadarJson(radar, status.now));
  }
  json camera = SourceJson(status.camera);
  camera["last_pose_age_s"] = Age(status.now, status.last_camera_pose);
  camera["silences"] = status.camera_silences;
  return json{{"data_time_s", status.now.seconds()},
              {"ticks", status.ticks},
              {"ended", status.ended},
              {"camera", camera},
              {"radars", radars}};
}

// The replies of posted commands meet their waiting requests here; shared with the posted
// commands, which may run after the handler is gone.
struct ControlHandler::Rendezvous {
  std::mutex mutex;
  std::condition_variable done;
  bool shutdown = false;
};

ControlHandler::ControlHandler(Estimator* estimator, std::vector<RadarChannel*> channels,
                               ControlHandlerOptions options)
    : estimator_(estimator),
      channels_(std::move(channels)),
      options_(options),
      rendezvous_(std::make_shared<Rendezvous>()) {
  assert(estimator_ != nullptr && !channels_.empty());
}

ControlHandler::~ControlHandler() {
  Shutdown();
}

void ControlHandler::Shutdown() {
  {
    const std::lock_guard lock(rendezvous_->mutex);
    rendezvous_->shutdown = true;
  }
  rendezvous_->done.notify_all();
}

json ControlHandler::Status(const std::vector<std::size_t>& radars) const {
  EstimatorStatus status = estimator_->CurrentStatus();
  std::vector<EstimatorStatus::Radar> chosen;
  for (const std::size_t radar : radars) {
    if (radar < status.radars.size()) chosen.push_back(std::move(status.radars[radar]));
  }
  status.radars = std::move(chosen);
  json reply = StatusJson(status);
  reply["ok"] = true;
  return reply;
}

json ControlHandler::RunOnEstimator(const std::string& command, const json& request,
                                    const std::vector<std::size_t>& radars) {
  struct Outcome {
    bool done = false;
    json radars = json::array();
  };
  auto outcome = std::make_shared<Outcome>();
  {
    const std::lock_guard lock(rendezvous_->mutex);
    if (rendezvous_->shutdown) return ErrorReply("radcald is stopping");
  }
  std::vector<RadarChannel*> channels;
  for (const std::size_t radar : radars) channels.push_back(channels_[radar]);
  estimator_->Post([rendezvous = rendezvous_, outcome, command, request, radars, channels,
                    estimator = estimator_] {
    json replies = json::array();
    for (std::size_t i = 0; i < radars.size(); ++i) {
      replies.push_back(ApplyCommand(command, request, radars[i], channels[i], estimator));
    }
    estimator->RefreshStatus();
    {
      const std::lock_guard lock(rendezvous->mutex);
      outcome->radars = std::move(replies);
      outcome->done = true;
    }
    rendezvous->done.notify_all();
  });
  std::unique_lock lock(rendezvous_->mutex);
  const bool finished = rendezvous_->done.wait_for(
      lock, options_.command_timeout, [&] { return outcome->done || rendezvous_->shutdown; });
  if (!outcome->done) {
    // The command stays queued and still runs if the estimator gets to it; the client is told
    // that its effect is unknown.
    spdlog::warn("control: {}: the estimator did not run it within {:.1f} s", command,
                 ToSeconds(options_.command_timeout));
    return ErrorReply(finished ? "radcald is stopping"
                               : fmt::format("{}: no answer from the estimator within {:.1f} s; "
                                             "it may still take effect",
                                             command, ToSeconds(options_.command_timeout)));
  }
  json reply{{"ok", true}, {"command", command}, {"radars", outcome->radars}};
  std::string errors;
  for (const json& radar : outcome->radars) {
    if (radar.at("ok").get<bool>()) continue;
    if (!errors.empty()) errors += "; ";
    errors += radar.at("error").get<std::string>();
  }
  if (!errors.empty()) {
    reply["ok"] = false;
    reply["error"] = errors;
  }
  return reply;
}

json ControlHandler::Handle(const json& request) {
  if (!request.is_object() || !request.contains("command") || !request["command"].is_string()) {
    return ErrorReply("a request is an object with a \"command\" string");
  }
  const std::string command = request["command"].get<std::string>();
  if (command != "status" && !IsCommand(command)) {
    return ErrorReply("unknown command '" + command +
                      "' (status, recalibrate, approve, reject, rollback, pause, resume)");
  }
  std::string names;
  for (const RadarChannel* channel : channels_) {
    names += (names.empty() ? "" : ", ") + channel->name();
  }
  std::vector<std::size_t> radars;
  if (request.contains("radar")) {
    if (!request["radar"].is_string()) return ErrorReply("\"radar\" must be a radar's name");
    const std::string name = request["radar"].get<std::string>();
    for (std::size_t i = 0; i < channels_.size(); ++i) {
      if (channels_[i]->name() == name) radars.push_back(i);
    }
    if (radars.empty()) return ErrorReply("unknown radar '" + name + "' (radars: " + names + ")");
  } else {
    const bool needs_one = command == "approve" || command == "reject" || command == "rollback";
    if (needs_one && channels_.size() > 1) {
      return ErrorReply(command + " changes one radar's calibration: name the radar (" + names +
                        ")");
    }
    for (std::size_t i = 0; i < channels_.size(); ++i) radars.push_back(i);
  }
  if (command == "rollback" && (!request.contains("n") || !request["n"].is_number_unsigned())) {
    return ErrorReply("rollback needs \"n\", a whole number >= 0 (0: the factory calibration)");
  }
  if (command == "status") return Status(radars);
  spdlog::info("control: {}{}", command,
               request.contains("radar") ? " " + request["radar"].get<std::string>() : "");
  return RunOnEstimator(command, request, radars);
}

}  // namespace radcal::daemon
