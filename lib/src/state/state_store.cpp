#include "radcal/state/state_store.hpp"

#include <algorithm>
#include <array>
#include <system_error>

#include "exact_time_json.hpp"
#include "radcal/io/atomic_file.hpp"
#include "state_files.hpp"

namespace radcal::state {
namespace {

using nlohmann::json;

constexpr unsigned kFolderMode = 0750;
constexpr char kVersionKey[] = "state_format_version";
constexpr char kRadarKey[] = "radar";
constexpr char kStateKey[] = "state";
constexpr char kTimeKey[] = "time_s";
constexpr char kResumeKey[] = "resume";
/// The members the store adds to the calibration's; a calibration may not have them.
constexpr std::array<const char*, 5> kDaemonKeys{kVersionKey, kRadarKey, kStateKey, kTimeKey,
                                                 kResumeKey};

Error InvalidName(std::string_view radar) {
  return Error{ErrorCode::kInvalidArgument,
               "invalid radar name '" + std::string(radar) + "' (1 to 255 of [a-z0-9_-])"};
}

Error ParseErrorIn(const std::filesystem::path& path, const std::string& what) {
  return Error{ErrorCode::kParseError, path.string() + ": " + what};
}

/// The active.json text of `active`; the caller has validated it.
std::string ActiveText(std::string_view radar, const ActiveCalibration& active) {
  json object = active.calibration.is_null() ? json::object() : active.calibration;
  object[kVersionKey] = StateStore::kStateFormatVersion;
  object[kRadarKey] = std::string(radar);
  object[kStateKey] = ToString(active.state);
  object[kResumeKey] = active.resume;
  return internal::DumpWithTime(object, kTimeKey, active.time, 2) + "\n";
}

Result<ActiveCalibration> ParseActive(const std::string& text, std::string_view radar,
                                      const std::filesystem::path& path) {
  Result<internal::JsonWithTime> parsed = internal::ParseJsonWithTime(text, kTimeKey);
  if (!parsed.ok()) return ParseErrorIn(path, "not JSON: " + parsed.error().message);
  json& object = parsed->value;
  if (!object.is_object()) return ParseErrorIn(path, "not a JSON object");

  const auto version = object.find(kVersionKey);
  if (version == object.end()) return ParseErrorIn(path, "no state_format_version");
  if (!version->is_number_integer() || *version != StateStore::kStateFormatVersion) {
    return ParseErrorIn(path, "state_format_version " + version->dump() +
                                  " is not supported (this build reads " +
                                  std::to_string(StateStore::kStateFormatVersion) + ")");
  }
  const auto name = object.find(kRadarKey);
  if (name == object.end() || !name->is_string()) return ParseErrorIn(path, "no radar name");
  if (name->get<std::string>() != radar) {
    return ParseErrorIn(path, "the file is radar '" + name->get<std::string>() +
                                  "''s, in the folder of radar '" + std::string(radar) + "'");
  }
  ActiveCalibration active;
  const auto state = object.find(kStateKey);
  if (state == object.end() || !state->is_string()) return ParseErrorIn(path, "no state");
  const std::optional<DaemonState> known = DaemonStateFromString(state->get<std::string>());
  if (!known) return ParseErrorIn(path, "unknown state '" + state->get<std::string>() + "'");
  active.state = *known;

  Result<Timestamp> time = internal::TimeOf(*parsed, kTimeKey);
  if (!time.ok()) return ParseErrorIn(path, time.error().message);
  active.time = *time;

  if (const auto resume = object.find(kResumeKey); resume != object.end()) {
    active.resume = std::move(*resume);
  }
  for (const char* key : kDaemonKeys) object.erase(key);
  if (!object.empty()) active.calibration = std::move(object);
  if (active.state != DaemonState::kUncalibrated && active.calibration.is_null()) {
    return ParseErrorIn(path,
                        "state " + std::string(ToString(active.state)) + " without a calibration");
  }
  return active;
}

Status ValidateActive(const ActiveCalibration& active) {
  const auto invalid = [](const std::string& what) {
    return Error{ErrorCode::kInvalidArgument, "active calibration: " + what};
  };
  if (active.calibration.is_null()) {
    if (active.state != DaemonState::kUncalibrated) {
      return invalid("state " + std::string(ToString(active.state)) + " needs a calibration");
    }
    return Status::Ok();
  }
  if (!active.calibration.is_object() || active.calibration.empty()) {
    return invalid("the calibration must be null or a non-empty JSON object");
  }
  for (const char* key : kDaemonKeys) {
    if (active.calibration.contains(key)) {
      return invalid(std::string("the calibration has the store's member '") + key + "'");
    }
  }
  return Status::Ok();
}

}  // namespace

const RadarState* StoredState::Find(std::string_view radar) const {
  for (const RadarState& state : radars) {
    if (state.radar == radar) return &state;
  }
  return nullptr;
}

Result<StateStore> StateStore::Open(const std::filesystem::path& directory) {
  if (directory.empty()) {
    return Error{ErrorCode::kInvalidArgument, "state directory: empty path"};
  }
  if (Status created = internal::EnsureFolder(directory, kFolderMode); !created.ok()) {
    return created.error();
  }
  std::error_code error;
  for (std::filesystem::directory_iterator it(directory, error), end; !error && it != end;
       it.increment(error)) {
    std::error_code ignored;
    // What interrupted writes of active.json left behind. Failing to remove one is harmless
    // (it is tried again on the next Open), so errors are ignored.
    if (IsValidRadarName(it->path().filename().string()) && it->is_directory(ignored)) {
      (void)io::RemoveStaleTemporaryFiles(it->path() / kActiveFileName);
    }
  }
  if (error) return internal::OsError(directory, "list the state directory", error.value());
  return StateStore(directory);
}

std::filesystem::path StateStore::RadarDirectory(std::string_view radar) const {
  return directory_ / std::string(radar);
}

std::filesystem::path StateStore::ActivePath(std::string_view radar) const {
  return RadarDirectory(radar) / kActiveFileName;
}

std::filesystem::path StateStore::HistoryPath(std::string_view radar) const {
  return RadarDirectory(radar) / kHistoryFileName;
}

Result<StoredState> StateStore::Load() const {
  std::vector<std::string> names;
  std::error_code error;
  for (std::filesystem::directory_iterator it(directory_, error), end; !error && it != end;
       it.increment(error)) {
    std::error_code ignored;
    const std::string name = it->path().filename().string();
    if (IsValidRadarName(name) && it->is_directory(ignored)) names.push_back(name);
  }
  if (error) return internal::OsError(directory_, "list the state directory", error.value());
  std::sort(names.begin(), names.end());

  StoredState stored;
  for (const std::string& name : names) {
    Result<RadarState> radar = LoadRadar(name);
    if (!radar.ok()) return radar.error();
    stored.radars.push_back(std::move(*radar));
  }
  return stored;
}

Result<RadarState> StateStore::LoadRadar(std::string_view radar) const {
  if (!IsValidRadarName(radar)) return InvalidName(radar);
  RadarState state;
  state.radar = std::string(radar);

  const std::filesystem::path active_path = ActivePath(radar);
  Result<std::optional<std::string>> text = internal::ReadFileIfExists(active_path);
  if (!text.ok()) return text.error();
  if (text->has_value()) {
    Result<ActiveCalibration> active = ParseActive(**text, radar, active_path);
    if (!active.ok()) return active.error();
    state.active = std::move(*active);
  }

  Result<HistoryContents> history = ReadHistoryFile(HistoryPath(radar), radar);
  if (!history.ok()) return history.error();
  state.history = std::move(*history);
  return state;
}

Status StateStore::WriteActive(std::string_view radar, const ActiveCalibration& active) const {
  if (!IsValidRadarName(radar)) return InvalidName(radar);
  if (Status valid = ValidateActive(active); !valid.ok()) {
    return Error{valid.error().code, ActivePath(radar).string() + ": " + valid.error().message};
  }
  if (Status folder = internal::EnsureFolder(RadarDirectory(radar), kFolderMode); !folder.ok()) {
    return folder;
  }
  return io::WriteFileAtomically(ActivePath(radar), ActiveText(radar, active));
}

Status StateStore::AppendHistory(const HistoryEntry& entry) const {
  if (!IsValidRadarName(entry.radar)) return InvalidName(entry.radar);
  if (Status folder = internal::EnsureFolder(RadarDirectory(entry.radar), kFolderMode);
      !folder.ok()) {
    return folder;
  }
  return AppendHistoryFile(HistoryPath(entry.radar), entry);
}

}  // namespace radcal::state
