// `radcal timeline`: the history of a radcald state directory as a table, optionally next to a
// reference extrinsic (a simulation's truth.json, with its mounting knock, or a target-based
// calibration).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "command_line.hpp"
#include "commands.hpp"
#include "radcal/calib/calibration_json.hpp"
#include "radcal/state/state_store.hpp"
#include "radcal/state/timeline.hpp"

namespace radcal::cli {
namespace {

// The reference of `path`: its T_cam_radar and time offset, and a truth.json's knock (the
// mounting from the knock on) when it has one.
Result<state::TimelineReference> ReadReference(const std::string& path) {
  Result<calib::ExtrinsicFile> extrinsic = calib::ReadExtrinsicFile(path);
  if (!extrinsic.ok()) return extrinsic.error();
  state::TimelineReference reference;
  reference.T_cr = extrinsic->T_cr;
  reference.time_offset_s = extrinsic->time_offset_s;
  std::ifstream in(path);
  const nlohmann::json document = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (document.is_object() && document.contains("knock") && document["knock"].is_object()) {
    const nlohmann::json& knock = document["knock"];
    if (!knock.contains("at_camera_time_s") || !knock["at_camera_time_s"].is_number() ||
        !knock.contains("T_cam_radar_after")) {
      return Error{ErrorCode::kParseError,
                   path + ": knock: expected at_camera_time_s and T_cam_radar_after"};
    }
    // The knocked mounting, by the same rules as any extrinsic.
    Result<geometry::SE3<double>> after =
        calib::ExtrinsicFromJson(knock["T_cam_radar_after"], path + ": knock");
    if (!after.ok()) return after.error();
    reference.changed_at = Timestamp::FromSeconds(knock["at_camera_time_s"].get<double>());
    reference.T_cr_after = *after;
  }
  return reference;
}

}  // namespace

int RunTimeline(const Arguments& args) {
  CommandLine command_line(
      "timeline",
      "Prints the history of a radcald state directory: when each radar calibrated, saw a drift\n"
      "and adopted a calibration, with the extrinsic of each event.",
      {
          {"--state-dir", "DIR", "radcald's state directory (required)"},
          {"--reference", "FILE",
           "a file with a T_cam_radar object (truth.json of radcal simulate, a result.json): "
           "prints each event's error against it, the knocked mounting after a knock"},
      });
  if (const auto exit_code = command_line.ParseOrExit(args)) return *exit_code;
  const auto state_dir = command_line.String("--state-dir", std::nullopt);
  if (const Error* error = FirstError(state_dir)) return UsageFailure(*error);

  std::optional<state::TimelineReference> reference;
  if (std::optional<std::string> file = command_line.Value("--reference")) {
    Result<state::TimelineReference> read = ReadReference(*file);
    if (!read.ok()) {
      std::fprintf(stderr, "radcal timeline: %s\n", read.error().ToString().c_str());
      return kExitFailure;
    }
    reference = std::move(*read);
  }
  if (!std::filesystem::is_directory(*state_dir)) {
    std::fprintf(stderr, "radcal timeline: %s: no such directory\n", state_dir->c_str());
    return kExitFailure;
  }
  Result<state::StateStore> store = state::StateStore::Open(*state_dir);
  if (!store.ok()) {
    std::fprintf(stderr, "radcal timeline: %s\n", store.error().ToString().c_str());
    return kExitFailure;
  }
  Result<state::StoredState> stored = store->Load();
  if (!stored.ok()) {
    std::fprintf(stderr, "radcal timeline: %s\n", stored.error().ToString().c_str());
    return kExitFailure;
  }
  std::fputs(state::FormatTimeline(*stored, reference).c_str(), stdout);
  return kExitOk;
}

}  // namespace radcal::cli
