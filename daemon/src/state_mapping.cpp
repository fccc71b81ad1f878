#include "radcal/daemon/state_mapping.hpp"

#include <cmath>
#include <numbers>
#include <utility>
#include <vector>

#include "radcal/calib/calibration_json.hpp"
#include "radcal/geometry/so3.hpp"

namespace radcal::daemon {

namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

nlohmann::json Vector3Json(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}

Error ParseError(const std::string& message) {
  return Error{ErrorCode::kParseError, "calibration estimate: " + message};
}

const char* ToString(calib::HeldDirection::Kind kind) {
  return kind == calib::HeldDirection::Kind::kRotation ? "rotation" : "translation";
}

}  // namespace

nlohmann::json EstimateJson(const online::CalibrationEstimate& estimate) {
  const online::Tangent sigma = estimate.Stddev();
  nlohmann::json matrix = nlohmann::json::array();
  for (int r = 0; r < online::kTangentSize; ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (int c = 0; c < online::kTangentSize; ++c) row.push_back(estimate.covariance(r, c));
    matrix.push_back(std::move(row));
  }
  nlohmann::json held = nlohmann::json::array();
  for (const calib::HeldDirection& direction : estimate.held_directions) {
    held.push_back(
        {{"kind", ToString(direction.kind)}, {"direction_c", Vector3Json(direction.direction_c)}});
  }
  return {
      {"status", "ok"},
      {"T_cam_radar", calib::ExtrinsicJson(estimate.T_cr)},
      {"time_offset_s", estimate.time_offset_s},
      {"scale", estimate.scale},
      {"scale_estimated", estimate.scale_estimated},
      {"stddev",
       {{"rotation_deg", Vector3Json(sigma.head<3>() * kRadToDeg)},
        {"translation_m", Vector3Json(sigma.segment<3>(3))},
        {"time_offset_s", sigma(6)},
        {"scale", estimate.scale_estimated ? nlohmann::json(std::sqrt(estimate.scale_variance))
                                           : nlohmann::json()}}},
      {"scale_variance", estimate.scale_variance},
      {"covariance",
       {{"parameters", {"rot_x", "rot_y", "rot_z", "t_x", "t_y", "t_z", "tau"}},
        {"units", {"rad", "rad", "rad", "m", "m", "m", "s"}},
        {"matrix", std::move(matrix)}}},
      {"held_at_prior", std::move(held)},
      {"window",
       {{"begin_s", estimate.window_begin.seconds()},
        {"end_s", estimate.window_end.seconds()},
        {"begin_ns", estimate.window_begin.ns()},
        {"end_ns", estimate.window_end.ns()}}},
  };
}

Result<online::CalibrationEstimate> EstimateFromJson(const nlohmann::json& json) {
  try {
    online::CalibrationEstimate estimate;
    const nlohmann::json& extrinsic = json.at("T_cam_radar");
    const nlohmann::json& q = extrinsic.at("quaternion_wxyz");
    Eigen::Quaterniond quaternion(q.at(0).get<double>(), q.at(1).get<double>(),
                                  q.at(2).get<double>(), q.at(3).get<double>());
    if (!(std::abs(quaternion.norm() - 1.0) < 1e-6)) return ParseError("quaternion is no rotation");
    quaternion.normalize();
    estimate.T_cr.R = quaternion.toRotationMatrix();
    // The rotation matrix is stored too, with more digits of the same rotation: prefer it.
    if (extrinsic.contains("rotation_matrix")) {
      const nlohmann::json& m = extrinsic.at("rotation_matrix");
      Eigen::Matrix3d R;
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) R(r, c) = m.at(r).at(c).get<double>();
      }
      if ((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() < 1e-9) estimate.T_cr.R = R;
    }
    const nlohmann::json& t = extrinsic.at("translation_m");
    estimate.T_cr.t =
        Eigen::Vector3d(t.at(0).get<double>(), t.at(1).get<double>(), t.at(2).get<double>());
    estimate.time_offset_s = json.at("time_offset_s").get<double>();
    estimate.scale = json.at("scale").get<double>();
    estimate.scale_estimated = json.at("scale_estimated").get<bool>();
    estimate.scale_variance = json.at("scale_variance").get<double>();
    const nlohmann::json& matrix = json.at("covariance").at("matrix");
    if (matrix.size() != online::kTangentSize) return ParseError("covariance is not 7 x 7");
    for (int r = 0; r < online::kTangentSize; ++r) {
      if (matrix.at(r).size() != online::kTangentSize) return ParseError("covariance is not 7 x 7");
      for (int c = 0; c < online::kTangentSize; ++c) {
        estimate.covariance(r, c) = matrix.at(r).at(c).get<double>();
      }
    }
    for (const nlohmann::json& held : json.at("held_at_prior")) {
      calib::HeldDirection direction;
      const std::string kind = held.at("kind").get<std::string>();
      if (kind != "rotation" && kind != "translation") return ParseError("unknown held kind");
      direction.kind = kind == "rotation" ? calib::HeldDirection::Kind::kRotation
                                          : calib::HeldDirection::Kind::kTranslation;
      const nlohmann::json& d = held.at("direction_c");
      direction.direction_c =
          Eigen::Vector3d(d.at(0).get<double>(), d.at(1).get<double>(), d.at(2).get<double>());
      estimate.held_directions.push_back(direction);
    }
    estimate.identified_basis = online::IdentifiedBasis(estimate.held_directions);
    const nlohmann::json& window = json.at("window");
    estimate.window_begin = Timestamp(window.at("begin_ns").get<std::int64_t>());
    estimate.window_end = Timestamp(window.at("end_ns").get<std::int64_t>());
    if (!estimate.covariance.allFinite() || !estimate.T_cr.t.allFinite() ||
        !std::isfinite(estimate.time_offset_s) || !(estimate.scale > 0)) {
      return ParseError("values are not finite");
    }
    return estimate;
  } catch (const nlohmann::json::exception& e) {
    return ParseError(e.what());
  }
}

state::DaemonState ToDaemonState(online::SupervisorState state) {
  switch (state) {
    case online::SupervisorState::kUncalibrated:
      return state::DaemonState::kUncalibrated;
    case online::SupervisorState::kCalibrated:
      return state::DaemonState::kCalibrated;
    case online::SupervisorState::kSuspect:
      return state::DaemonState::kSuspect;
    case online::SupervisorState::kDrifted:
      return state::DaemonState::kDrifted;
  }
  return state::DaemonState::kUncalibrated;
}

online::SupervisorState ToSupervisorState(state::DaemonState state) {
  switch (state) {
    case state::DaemonState::kUncalibrated:
      return online::SupervisorState::kUncalibrated;
    case state::DaemonState::kCalibrated:
      return online::SupervisorState::kCalibrated;
    case state::DaemonState::kSuspect:
      return online::SupervisorState::kSuspect;
    case state::DaemonState::kDrifted:
      return online::SupervisorState::kDrifted;
  }
  return online::SupervisorState::kUncalibrated;
}

namespace {

state::HistoryEvent ToHistoryEvent(online::SupervisorEventKind kind) {
  switch (kind) {
    case online::SupervisorEventKind::kCalibrationAccepted:
      return state::HistoryEvent::kCalibrationAccepted;
    case online::SupervisorEventKind::kCalibrationRejected:
      return state::HistoryEvent::kCalibrationRejected;
    case online::SupervisorEventKind::kDriftSuspected:
      return state::HistoryEvent::kDriftSuspected;
    case online::SupervisorEventKind::kDriftConfirmed:
      return state::HistoryEvent::kDriftConfirmed;
    case online::SupervisorEventKind::kCalibrationAdopted:
      return state::HistoryEvent::kCalibrationAdopted;
    case online::SupervisorEventKind::kRollback:
      return state::HistoryEvent::kRollback;
  }
  return state::HistoryEvent::kCalibrationRejected;
}

}  // namespace

state::HistoryEntry HistoryEntryOf(const ChannelEvent& event) {
  state::HistoryEntry entry;
  entry.radar = event.radar_name;
  entry.event = ToHistoryEvent(event.event.kind);
  entry.state = ToDaemonState(event.event.state);
  entry.reason = event.event.reason;
  entry.time = event.outcome != nullptr ? event.outcome->window_end : event.event.time;
  const bool about_the_window =
      event.event.kind == online::SupervisorEventKind::kCalibrationAccepted ||
      event.event.kind == online::SupervisorEventKind::kCalibrationRejected;
  if (about_the_window && event.outcome != nullptr) {
    calib::CalibrationInputs inputs;
    inputs.window_begin_s = event.outcome->window_begin.seconds();
    inputs.window_end_s = event.outcome->window_end.seconds();
    entry.calibration =
        calib::CalibrationResultJson(event.outcome->report, event.outcome->options, inputs);
    // The solve's wall time is the one member that differs between two replays of the same
    // recording at speed max, whose history must be the same byte for byte: it is left out.
    if (entry.calibration.contains("solver")) entry.calibration["solver"].erase("total_time_s");
  } else if (event.event.estimate) {
    entry.calibration = EstimateJson(*event.event.estimate);
  }
  return entry;
}

state::ActiveCalibration ActiveCalibrationOf(const online::CalibrationSupervisor& supervisor,
                                             Timestamp time) {
  state::ActiveCalibration stored;
  stored.state = ToDaemonState(supervisor.state());
  stored.time = time;
  nlohmann::json resume = nlohmann::json::object();
  if (const online::CalibrationEstimate* active = supervisor.active()) {
    stored.calibration = EstimateJson(*active);
    resume["active"] = stored.calibration;
  }
  if (supervisor.state() == online::SupervisorState::kDrifted) {
    if (const online::CalibrationEstimate* candidate = supervisor.candidate()) {
      resume["candidate"] = EstimateJson(*candidate);
    }
  }
  stored.resume = std::move(resume);
  return stored;
}

Status ResumeSupervisor(const state::ActiveCalibration& stored,
                        online::CalibrationSupervisor* supervisor) {
  std::optional<online::CalibrationEstimate> active;
  std::optional<online::CalibrationEstimate> candidate;
  if (stored.resume.is_object() && stored.resume.contains("active")) {
    Result<online::CalibrationEstimate> parsed = EstimateFromJson(stored.resume.at("active"));
    if (!parsed.ok()) return parsed.error();
    active = std::move(*parsed);
  }
  if (stored.resume.is_object() && stored.resume.contains("candidate")) {
    Result<online::CalibrationEstimate> parsed = EstimateFromJson(stored.resume.at("candidate"));
    if (!parsed.ok()) return parsed.error();
    candidate = std::move(*parsed);
  }
  return supervisor->Restore(active, ToSupervisorState(stored.state), candidate);
}

}  // namespace radcal::daemon
