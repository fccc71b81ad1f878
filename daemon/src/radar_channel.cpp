#include "radcal/daemon/radar_channel.hpp"

#include <cassert>
#include <utility>

#include "radcal/state/daemon_state.hpp"

namespace radcal::daemon {

bool RadarChannelOptions::IsValid(std::string* error) const {
  std::string why;
  const auto fail = [&](const std::string& message) {
    if (error != nullptr) *error = message;
    return false;
  };
  if (!state::IsValidRadarName(name)) return fail("radar name '" + name + "' is not [a-z0-9_-]+");
  if (!window.IsValid(&why)) return fail(why);
  if (!monitor.IsValid(&why)) return fail(why);
  if (!calibration.IsValid(&why)) return fail("calibration: " + why);
  if (!supervisor.IsValid(&why)) return fail(why);
  if (cooldown < Duration(0)) return fail("cooldown must be >= 0");
  if (min_span <= Duration(0) || min_span > window.length) {
    return fail("min_span must be > 0 and at most the window length");
  }
  return true;
}

const char* ToString(SolveGate gate) {
  switch (gate) {
    case SolveGate::kStarted:
      return "started";
    case SolveGate::kMotion:
      return "waiting for motion";
    case SolveGate::kSpan:
      return "filling the window";
    case SolveGate::kCooldown:
      return "cooldown";
    case SolveGate::kWorkerBusy:
      return "worker busy";
    case SolveGate::kPaused:
      return "paused";
  }
  return "?";
}

namespace {

// With a factory calibration, every solve carries it as a prior on T_cr, which holds the rotation
// and translation directions the motion cannot show (a car on a plane never shows the radar's
// height) and names them: those two groups need not be shown. Nothing holds the time offset and
// the scale, and the window must still have enough data.
bool ReadyWithPrior(const online::ExcitationReport& report) {
  if (!report.enough_data) return false;
  for (const online::GroupExcitation& group : report.groups) {
    const bool held = group.group == online::ParameterGroup::kRotation ||
                      group.group == online::ParameterGroup::kTranslation;
    if (group.required && !group.shown && !held) return false;
  }
  return true;
}

}  // namespace

RadarChannel::RadarChannel(RadarChannelOptions options)
    : options_(std::move(options)),
      window_(options_.window),
      monitor_(options_.monitor),
      supervisor_(options_.supervisor, options_.factory) {
  assert(options_.IsValid(nullptr));
}

online::Admission RadarChannel::AddRadarFrame(RadarFrame frame) {
  return window_.AddRadarFrame(std::move(frame));
}

online::Admission RadarChannel::AddCameraPose(const StampedPose& pose) {
  return window_.AddCameraPose(pose);
}

std::optional<CalibrationJob> RadarChannel::Tick(Timestamp now, bool worker_idle,
                                                 std::uint64_t id) {
  window_.Trim(now);
  last_report_ = monitor_.Evaluate(window_, now);
  const bool on_demand = solve_requested_ && !window_.empty();
  if (paused_ && !on_demand) {
    last_gate_ = SolveGate::kPaused;
    return std::nullopt;
  }
  if (!on_demand) {
    const bool motion_ready =
        last_report_->ready || (options_.factory.has_value() && ReadyWithPrior(*last_report_));
    if (!motion_ready) {
      last_gate_ = SolveGate::kMotion;
      return std::nullopt;
    }
    if (last_report_->span_s < ToSeconds(options_.min_span) - 1e-6) {
      last_gate_ = SolveGate::kSpan;
      return std::nullopt;
    }
    if (last_snapshot_ && now - *last_snapshot_ < options_.cooldown) {
      last_gate_ = SolveGate::kCooldown;
      return std::nullopt;
    }
  }
  if (!worker_idle) {
    last_gate_ = SolveGate::kWorkerBusy;
    return std::nullopt;
  }
  solve_requested_ = false;
  last_gate_ = SolveGate::kStarted;
  last_snapshot_ = now;
  ++solves_started_;
  CalibrationJob job;
  job.id = id;
  job.snapshot = window_.Snapshot();
  job.options = options_.calibration;
  job.submitted_at = now;
  return job;
}

std::vector<online::SupervisorEvent> RadarChannel::OnOutcome(const CalibrationOutcome& outcome,
                                                             Timestamp now) {
  last_solve_ = outcome.report;
  return supervisor_.OnCalibration(outcome.report, outcome.window_begin, outcome.window_end, now);
}

}  // namespace radcal::daemon
