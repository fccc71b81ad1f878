#include "status_text.hpp"

#include <cstdio>
#include <string>
#include <vector>

namespace radcal::control {
namespace {

using nlohmann::json;

std::string Fixed(double value, int decimals) {
  char text[64];
  std::snprintf(text, sizeof(text), "%.*f", decimals, value);
  return text;
}

std::string Significant(double value) {
  char text[64];
  std::snprintf(text, sizeof(text), "%.4g", value);
  return text;
}

double Number(const json& object, const char* key) {
  return object.contains(key) && object[key].is_number() ? object[key].get<double>() : 0.0;
}

std::uint64_t Count(const json& object, const char* key) {
  return object.contains(key) && object[key].is_number_unsigned() ? object[key].get<std::uint64_t>()
                                                                  : 0;
}

std::string String(const json& object, const char* key) {
  return object.contains(key) && object[key].is_string() ? object[key].get<std::string>() : "";
}

std::string Triple(const json& values, int decimals) {
  if (!values.is_array() || values.size() != 3) return "?";
  std::string text = "[";
  for (std::size_t i = 0; i < 3; ++i) {
    if (i > 0) text += ", ";
    text += values[i].is_number() ? Fixed(values[i].get<double>(), decimals) : "?";
  }
  return text + "]";
}

// "not_accepted" -> "not accepted": the protocol's names as words.
std::string Words(std::string name) {
  for (char& c : name) {
    if (c == '_') c = ' ';
  }
  return name;
}

std::string Age(const json& value) {
  return value.is_number() ? Fixed(value.get<double>(), 2) + " s ago" : "none yet";
}

std::string Join(const json& words, const char* separator) {
  std::string text;
  if (!words.is_array()) return text;
  for (const json& word : words) {
    if (!word.is_string()) continue;
    if (!text.empty()) text += separator;
    text += word.get<std::string>();
  }
  return text;
}

std::string Errors(const json& source) {
  std::string text;
  if (!source.contains("errors") || !source["errors"].is_object()) return text;
  for (const auto& [name, count] : source["errors"].items()) {
    text += ", " + name + " " + std::to_string(count.is_number() ? count.get<std::uint64_t>() : 0);
  }
  return text;
}

void ActiveCalibration(const json& active, std::string* out) {
  if (!active.is_object()) {
    *out += "  active calibration: none (not calibrated yet)\n";
    return;
  }
  *out += "  active calibration (T_cam_radar, +- 3 sigma):\n";
  *out += "    rotation     " + Triple(active["rotation_vector_deg"], 3) + " deg +- " +
          Triple(active["rotation_3sigma_deg"], 3) + " deg (rotation vector)\n";
  *out += "    translation  " + Triple(active["translation_m"], 4) + " m +- " +
          Triple(active["translation_3sigma_m"], 4) + " m\n";
  *out += "    time offset  " + Fixed(Number(active, "time_offset_s"), 4) + " s +- " +
          Fixed(Number(active, "time_offset_3sigma_s"), 4) + " s\n";
  const bool estimated = active.contains("scale_estimated") && active["scale_estimated"] == true;
  *out += "    scale        " + Fixed(Number(active, "scale"), 4) +
          (estimated ? " +- " + Fixed(Number(active, "scale_3sigma"), 4) : " (fixed)") + "\n";
  if (active.contains("held_directions") && active["held_directions"].is_array()) {
    for (const json& held : active["held_directions"]) {
      *out += "    held at the prior (not seen by the motion): " + String(held, "kind") +
              (String(held, "kind") == "rotation" ? " about " : " along ") +
              Triple(held["direction_c"], 2) + " (camera frame)\n";
    }
  }
}

void Groups(const json& groups, std::string* out) {
  if (!groups.is_object()) return;
  *out += "  parameters:\n";
  for (const char* name : {"rotation", "translation", "time_offset", "scale"}) {
    if (!groups.contains(name)) continue;
    const json& group = groups[name];
    std::string line = "    " + Words(name) + ": " + Words(String(group, "status"));
    const double bound = Number(group, "bound_3sigma");
    const std::string unit = String(group, "unit");
    if (group.contains("bound_3sigma") && group["bound_3sigma"].is_number()) {
      line += ", 3 sigma " + Significant(bound) + (unit.empty() ? "" : " " + unit);
    }
    line += ", progress " + Fixed(100.0 * Number(group, "progress"), 0) + " %";
    if (group.contains("motion_shown") && group["motion_shown"].is_boolean()) {
      line += group["motion_shown"].get<bool>() ? "; the motion shows it" : "; motion needed";
    }
    *out += line + "\n";
  }
}

void Counters(const json& counters, std::string* out) {
  if (!counters.is_object()) return;
  std::string line = "  windows: " + std::to_string(Count(counters, "windows_seen")) + " solved, " +
                     std::to_string(Count(counters, "windows_accepted")) + " accepted";
  std::string rejections;
  if (counters.contains("rejections") && counters["rejections"].is_object()) {
    for (const auto& [reason, count] : counters["rejections"].items()) {
      rejections += (rejections.empty() ? "" : ", ") + Words(reason) + " " +
                    std::to_string(count.is_number() ? count.get<std::uint64_t>() : 0);
    }
  }
  *out += line + "; rejected: " + (rejections.empty() ? "none" : rejections) + "\n";
  if (counters.contains("window") && counters["window"].is_object()) {
    const json& window = counters["window"];
    for (const char* kind : {"radar", "camera"}) {
      if (!window.contains(kind)) continue;
      const json& c = window[kind];
      const std::uint64_t refused =
          Count(c, "refused_non_finite") + Count(c, "refused_out_of_order") +
          Count(c, "refused_ahead_of_clock") + Count(c, "refused_non_unit_quaternion");
      *out += std::string("  ") + kind + (std::string(kind) == "radar" ? " frames" : " poses") +
              " in the window: " + std::to_string(Count(c, "accepted")) + " taken, " +
              std::to_string(refused) + " refused (non-finite " +
              std::to_string(Count(c, "refused_non_finite")) + ", out of order " +
              std::to_string(Count(c, "refused_out_of_order")) + ", ahead of the clock " +
              std::to_string(Count(c, "refused_ahead_of_clock")) + "), " +
              std::to_string(Count(c, "dropped_by_cap")) + " dropped by the cap\n";
    }
  }
  if (counters.contains("source") && counters["source"].is_object()) {
    const json& source = counters["source"];
    *out += "  radar source: " + String(source, "description") + ": " +
            std::to_string(Count(source, "delivered")) + " delivered, " +
            std::to_string(Count(source, "dropped")) + " dropped" + Errors(source) +
            (source.contains("ended") && source["ended"] == true
                 ? ", ended (" + String(source, "end_reason") + ")"
                 : "") +
            "\n";
  }
}

void Radar(const json& radar, const json& camera, std::string* out) {
  std::string state = String(radar, "state");
  if (radar.contains("paused") && radar["paused"] == true) state += ", paused";
  *out += "radar " + String(radar, "name") + ": " + state + "\n";
  ActiveCalibration(radar.contains("active") ? radar["active"] : json(nullptr), out);
  Groups(radar.contains("groups") ? radar["groups"] : json(nullptr), out);
  const std::string needed =
      Join(radar.contains("motion_needed") ? radar["motion_needed"] : json(), "; ");
  *out += "  motion still needed: " +
          (needed.empty() ? std::string("none, the motion shows every parameter") : needed) + "\n";
  *out += "  next solve: " + String(radar, "solve_gate") + "\n";
  Counters(radar.contains("counters") ? radar["counters"] : json(nullptr), out);
  *out += "  last radar frame " +
          Age(radar.contains("last_radar_frame_age_s") ? radar["last_radar_frame_age_s"] : json()) +
          ", last camera pose " +
          Age(camera.contains("last_pose_age_s") ? camera["last_pose_age_s"] : json()) + "\n";
}

}  // namespace

std::string FormatStatus(const json& status) {
  std::string out = "radcald: daemon time " + Fixed(Number(status, "data_time_s"), 3) + " s, " +
                    std::to_string(Count(status, "ticks")) + " ticks" +
                    (status.contains("ended") && status["ended"] == true ? ", inputs ended" : "") +
                    "\n";
  const json camera =
      status.contains("camera") && status["camera"].is_object() ? status["camera"] : json::object();
  if (status.contains("radars") && status["radars"].is_array()) {
    for (const json& radar : status["radars"]) {
      out += "\n";
      Radar(radar, camera, &out);
    }
  }
  out += "\ncamera: " + String(camera, "description") + ": " +
         std::to_string(Count(camera, "delivered")) + " poses delivered, " +
         std::to_string(Count(camera, "dropped")) + " dropped" + Errors(camera) + "\n";
  return out;
}

}  // namespace radcal::control
