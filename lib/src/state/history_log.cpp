#include "radcal/state/history_log.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <optional>
#include <utility>

#include "exact_time_json.hpp"
#include "state_files.hpp"

namespace radcal::state {
namespace {

using nlohmann::json;

constexpr char kTimeKey[] = "time_s";

std::string At(std::string_view source, std::size_t line, std::string_view what) {
  std::string message(source);
  message += ':';
  message += std::to_string(line);
  message += ": ";
  message += what;
  return message;
}

/// The string member `key` of `object`, or why there is none.
Result<std::string> StringMember(const json& object, const char* key) {
  const auto it = object.find(key);
  if (it == object.end()) return Error{ErrorCode::kParseError, std::string("no ") + key};
  if (!it->is_string()) {
    return Error{ErrorCode::kParseError, std::string(key) + " is not a string"};
  }
  return it->get<std::string>();
}

/// The entry of one line that is JSON, or what keeps it from being one.
Result<HistoryEntry> EntryOf(const internal::JsonWithTime& parsed) {
  const json& value = parsed.value;
  const auto fail = [](std::string what) { return Error{ErrorCode::kParseError, std::move(what)}; };
  if (!value.is_object()) return fail("not a JSON object");
  HistoryEntry entry;
  Result<Timestamp> time = internal::TimeOf(parsed, kTimeKey);
  if (!time.ok()) return time.error();
  entry.time = *time;

  Result<std::string> event = StringMember(value, "event");
  if (!event.ok()) return event.error();
  const std::optional<HistoryEvent> known_event = HistoryEventFromString(*event);
  if (!known_event) return fail("unknown event '" + *event + "'");
  entry.event = *known_event;

  Result<std::string> state = StringMember(value, "state");
  if (!state.ok()) return state.error();
  const std::optional<DaemonState> known_state = DaemonStateFromString(*state);
  if (!known_state) return fail("unknown state '" + *state + "'");
  entry.state = *known_state;

  Result<std::string> radar = StringMember(value, "radar");
  if (!radar.ok()) return radar.error();
  if (!IsValidRadarName(*radar)) return fail("invalid radar name '" + *radar + "'");
  entry.radar = std::move(*radar);

  Result<std::string> reason = StringMember(value, "reason");
  if (!reason.ok()) return reason.error();
  entry.reason = std::move(*reason);

  const auto calibration = value.find("calibration");
  if (calibration != value.end() && !calibration->is_null()) {
    if (!calibration->is_object()) return fail("calibration is not a JSON object");
    entry.calibration = *calibration;
  }
  return entry;
}

Status WriteAll(int fd, std::string_view data, const std::filesystem::path& path) {
  while (!data.empty()) {
    const ssize_t written = ::write(fd, data.data(), data.size());
    if (written < 0) {
      if (errno == EINTR) continue;
      return internal::OsError(path, "append", errno);
    }
    data.remove_prefix(static_cast<std::size_t>(written));
  }
  return Status::Ok();
}

/// Reads [offset, offset + size) of the file.
Result<std::string> ReadAt(int fd, std::uint64_t offset, std::size_t size,
                           const std::filesystem::path& path) {
  std::string bytes(size, '\0');
  std::size_t done = 0;
  while (done < size) {
    const ssize_t n =
        ::pread(fd, bytes.data() + done, size - done, static_cast<off_t>(offset + done));
    if (n < 0) {
      if (errno == EINTR) continue;
      return internal::OsError(path, "read", errno);
    }
    if (n == 0) {
      return Error{ErrorCode::kIoError, path.string() + ": read: the file shrank while reading"};
    }
    done += static_cast<std::size_t>(n);
  }
  return bytes;
}

/// The position just after the last '\n' in [0, end), or 0 when there is none.
Result<std::uint64_t> StartOfLineEndingAt(int fd, std::uint64_t end,
                                          const std::filesystem::path& path) {
  constexpr std::uint64_t kChunk = 65536;
  while (end > 0) {
    const std::uint64_t begin = end > kChunk ? end - kChunk : 0;
    Result<std::string> bytes = ReadAt(fd, begin, static_cast<std::size_t>(end - begin), path);
    if (!bytes.ok()) return bytes.error();
    const std::size_t newline = bytes->rfind('\n');
    if (newline != std::string::npos) return begin + newline + 1;
    end = begin;
  }
  return std::uint64_t{0};
}

/// Truncates a torn last line away (see the header): after it the file is empty or ends with the
/// newline of a line that is JSON.
Status RemoveTornTail(int fd, const std::filesystem::path& path) {
  struct stat info {};
  if (::fstat(fd, &info) != 0) return internal::OsError(path, "stat", errno);
  const auto size = static_cast<std::uint64_t>(info.st_size);
  if (size == 0) return Status::Ok();
  Result<std::string> last_byte = ReadAt(fd, size - 1, 1, path);
  if (!last_byte.ok()) return last_byte.error();
  std::uint64_t keep = size;
  if ((*last_byte)[0] != '\n') {
    Result<std::uint64_t> start = StartOfLineEndingAt(fd, size, path);
    if (!start.ok()) return start.error();
    keep = *start;
  } else {
    Result<std::uint64_t> start = StartOfLineEndingAt(fd, size - 1, path);
    if (!start.ok()) return start.error();
    Result<std::string> line =
        ReadAt(fd, *start, static_cast<std::size_t>(size - 1 - *start), path);
    if (!line.ok()) return line.error();
    if (!internal::IsJsonText(*line)) keep = *start;
  }
  if (keep == size) return Status::Ok();
  if (::ftruncate(fd, static_cast<off_t>(keep)) != 0) {
    return internal::OsError(path, "truncate the torn last line", errno);
  }
  if (::fsync(fd) != 0) return internal::OsError(path, "fsync after truncating", errno);
  return Status::Ok();
}

}  // namespace

Result<std::string> FormatHistoryLine(const HistoryEntry& entry) {
  if (!IsValidRadarName(entry.radar)) {
    return Error{ErrorCode::kInvalidArgument,
                 "invalid radar name '" + entry.radar + "' (1 to 255 of [a-z0-9_-])"};
  }
  if (!entry.calibration.is_null() && !entry.calibration.is_object()) {
    return Error{ErrorCode::kInvalidArgument,
                 "history entry: calibration must be null or a JSON object"};
  }
  json object = {{"event", ToString(entry.event)},
                 {"state", ToString(entry.state)},
                 {"radar", entry.radar},
                 {"reason", entry.reason}};
  if (!entry.calibration.is_null()) object["calibration"] = entry.calibration;
  std::string line = internal::DumpWithTime(object, kTimeKey, entry.time, -1);
  line += '\n';
  return line;
}

HistoryContents ParseHistory(std::string_view text, std::string_view source,
                             std::string_view radar) {
  HistoryContents contents;
  std::size_t line_number = 0;
  while (!text.empty()) {
    ++line_number;
    const std::size_t newline = text.find('\n');
    const bool complete = newline != std::string_view::npos;
    const std::string_view line = complete ? text.substr(0, newline) : text;
    text.remove_prefix(complete ? newline + 1 : text.size());
    const bool last = text.empty();

    Result<internal::JsonWithTime> value = internal::ParseJsonWithTime(line, kTimeKey);
    if (!complete || (last && !value.ok())) {
      contents.problems.push_back(
          {line_number, true,
           At(source, line_number,
              std::string(!complete ? "last line has no newline" : "last line is not JSON") +
                  " (an append cut short by a crash); skipped, and removed before the next "
                  "append")});
      continue;
    }
    if (!value.ok()) {
      contents.problems.push_back(
          {line_number, false, At(source, line_number, "not JSON: " + value.error().message)});
      continue;
    }
    Result<HistoryEntry> entry = EntryOf(*value);
    if (!entry.ok()) {
      contents.problems.push_back(
          {line_number, false, At(source, line_number, entry.error().message)});
      continue;
    }
    if (!radar.empty() && entry->radar != radar) {
      contents.problems.push_back({line_number, false,
                                   At(source, line_number,
                                      "an entry of radar '" + entry->radar +
                                          "' in the history of '" + std::string(radar) + "'")});
      continue;
    }
    contents.entries.push_back(std::move(*entry));
  }
  return contents;
}

Result<HistoryContents> ReadHistoryFile(const std::filesystem::path& path, std::string_view radar) {
  Result<std::optional<std::string>> text = internal::ReadFileIfExists(path);
  if (!text.ok()) return text.error();
  if (!text->has_value()) return HistoryContents{};
  return ParseHistory(**text, path.string(), radar);
}

Status AppendHistoryFile(const std::filesystem::path& path, const HistoryEntry& entry) {
  Result<std::string> line = FormatHistoryLine(entry);
  if (!line.ok()) return Error{line.error().code, path.string() + ": " + line.error().message};

  bool created = false;
  int fd = ::open(path.c_str(), O_RDWR | O_APPEND | O_CLOEXEC);
  if (fd < 0 && errno == ENOENT) {
    fd = ::open(path.c_str(), O_RDWR | O_APPEND | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    created = fd >= 0;
    // Created by someone else in between: append to theirs.
    if (fd < 0 && errno == EEXIST) fd = ::open(path.c_str(), O_RDWR | O_APPEND | O_CLOEXEC);
  }
  if (fd < 0) return internal::OsError(path, "open for appending", errno);

  Status status = created ? Status::Ok() : RemoveTornTail(fd, path);
  // One write of the whole line: O_APPEND puts it at the end as one piece.
  if (status.ok()) status = WriteAll(fd, *line, path);
  if (status.ok() && ::fsync(fd) != 0) status = internal::OsError(path, "fsync", errno);
  if (::close(fd) != 0 && status.ok()) status = internal::OsError(path, "close", errno);
  if (status.ok() && created) {
    const std::filesystem::path folder =
        path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
    status = internal::SyncFolder(folder);
  }
  return status;
}

}  // namespace radcal::state
