#include "radcal/state/timeline.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "radcal/geometry/so3.hpp"

namespace radcal::state {

namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

struct Row {
  const RadarState* radar;
  const HistoryEntry* entry;
};

// The extrinsic of a result.json-shaped object, when it has one.
std::optional<geometry::SE3<double>> ExtrinsicOf(const nlohmann::json& calibration) {
  if (!calibration.is_object() || !calibration.contains("T_cam_radar")) return std::nullopt;
  const nlohmann::json& extrinsic = calibration.at("T_cam_radar");
  if (!extrinsic.is_object()) return std::nullopt;
  try {
    geometry::SE3<double> T_cr;
    const nlohmann::json& m = extrinsic.at("rotation_matrix");
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) T_cr.R(r, c) = m.at(r).at(c).get<double>();
    }
    const nlohmann::json& t = extrinsic.at("translation_m");
    T_cr.t = Eigen::Vector3d(t.at(0).get<double>(), t.at(1).get<double>(), t.at(2).get<double>());
    return T_cr;
  } catch (const nlohmann::json::exception&) {
    return std::nullopt;
  }
}

std::optional<double> NumberOf(const nlohmann::json& object, const char* key) {
  if (!object.is_object() || !object.contains(key) || !object.at(key).is_number()) {
    return std::nullopt;
  }
  return object.at(key).get<double>();
}

// Where the data behind an entry began: the window of a solve, or of a fused calibration.
std::optional<double> WindowBeginOf(const nlohmann::json& calibration) {
  if (!calibration.is_object()) return std::nullopt;
  if (calibration.contains("inputs")) {
    if (std::optional<double> begin = NumberOf(calibration.at("inputs"), "window_begin_s")) {
      return begin;
    }
  }
  if (calibration.contains("window")) return NumberOf(calibration.at("window"), "begin_s");
  return std::nullopt;
}

}  // namespace

std::string FormatTimeline(const StoredState& stored,
                           const std::optional<TimelineReference>& reference) {
  std::vector<Row> rows;
  double origin_s = std::numeric_limits<double>::infinity();
  for (const RadarState& radar : stored.radars) {
    for (const HistoryEntry& entry : radar.history.entries) {
      rows.push_back({&radar, &entry});
      if (std::optional<double> begin = WindowBeginOf(entry.calibration)) {
        origin_s = std::min(origin_s, *begin);
      }
    }
  }
  std::stable_sort(rows.begin(), rows.end(),
                   [](const Row& a, const Row& b) { return a.entry->time < b.entry->time; });
  if (rows.empty()) return "timeline: no events\n";
  if (!std::isfinite(origin_s)) origin_s = rows.front().entry->time.seconds();

  std::string out =
      fmt::format("{:>9}  {:<10} {:<21} {:<13} {:<22} {:<25} {:>8} {:>8}", "time [s]", "radar",
                  "event", "state", "rotation [deg]", "t_cr [m]", "tau [ms]", "scale");
  if (reference) out += fmt::format("  {:>9} {:>9} {:>9}", "rot [deg]", "t [cm]", "tau [ms]");
  out += "\n";
  for (const Row& row : rows) {
    const HistoryEntry& entry = *row.entry;
    out += fmt::format("{:9.1f}  {:<10} {:<21} {:<13}", entry.time.seconds() - origin_s,
                       row.radar->radar, ToString(entry.event), ToString(entry.state));
    const std::optional<geometry::SE3<double>> T_cr = ExtrinsicOf(entry.calibration);
    if (!T_cr) {
      out += "  " + entry.reason + "\n";
      continue;
    }
    const Eigen::Vector3d rotation_deg = kRadToDeg * geometry::LogSO3<double>(T_cr->R);
    const std::optional<double> tau = NumberOf(entry.calibration, "time_offset_s");
    const std::optional<double> scale = NumberOf(entry.calibration, "scale");
    out +=
        fmt::format(" {:6.2f} {:6.2f} {:6.2f}    {:7.4f} {:7.4f} {:7.4f}   {:8.2f} {:8.4f}",
                    rotation_deg.x(), rotation_deg.y(), rotation_deg.z(), T_cr->t.x(), T_cr->t.y(),
                    T_cr->t.z(), tau ? 1e3 * *tau : std::nan(""), scale.value_or(std::nan("")));
    if (reference) {
      const bool after = reference->changed_at && entry.time > *reference->changed_at;
      const geometry::SE3<double>& truth = after ? reference->T_cr_after : reference->T_cr;
      const double rotation_error_deg =
          kRadToDeg * geometry::LogSO3<double>(T_cr->R * truth.R.transpose()).norm();
      const double translation_error_cm = 100.0 * (T_cr->t - truth.t).norm();
      const double tau_error_ms =
          tau && reference->time_offset_s ? 1e3 * (*tau - *reference->time_offset_s) : std::nan("");
      out += fmt::format("  {:9.3f} {:9.2f} {:9.2f}", rotation_error_deg, translation_error_cm,
                         tau_error_ms);
    }
    out += "\n";
  }
  return out;
}

}  // namespace radcal::state
