// The YAML walk: every map of the document is matched against the schema, key by key, so that
// each problem is found where it is and reported with the line of its key.
#include "radcal/daemon/config_loader.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <system_error>
#include <utility>

#include "config_table.hpp"
#include "config_validation.hpp"
#include "suggest.hpp"

namespace radcal::daemon {

std::string ConfigError::ToString() const {
  std::string text = file;
  if (line > 0) text += ":" + std::to_string(line);
  if (!text.empty()) text += ": ";
  if (!key.empty()) text += key + ": ";
  return text + message;
}

std::string ToString(const std::vector<ConfigError>& errors) {
  std::string text;
  for (const ConfigError& error : errors) text += error.ToString() + "\n";
  return text;
}

namespace {

using detail::KeyDef;
using detail::Value;

int LineOf(const YAML::Node& node) {
  return node.Mark().line >= 0 ? node.Mark().line + 1 : 0;
}

/// What a node is, for "expected ..., found ..." messages.
std::string Found(const YAML::Node& node) {
  if (node.IsNull()) return "null";
  if (node.IsMap()) return "a map";
  if (node.IsSequence()) return "a list";
  if (node.Tag() == "!") return "the quoted string \"" + node.Scalar() + "\"";
  return "'" + node.Scalar() + "'";
}

/// A plain scalar: neither quoted nor a map or list. Numbers and bools must be plain, so that
/// "5" (a string) is told from 5.
bool IsPlainScalar(const YAML::Node& node) {
  return node.IsScalar() && node.Tag() != "!";
}

/// Decimal or 0x-hexadecimal, optionally signed; the whole text.
std::optional<std::int64_t> ParseInt(std::string_view text) {
  bool negative = false;
  if (!text.empty() && (text.front() == '-' || text.front() == '+')) {
    negative = text.front() == '-';
    text.remove_prefix(1);
  }
  int base = 10;
  if (text.size() > 2 && text[0] == '0' && (text[1] == 'x' || text[1] == 'X')) {
    base = 16;
    text.remove_prefix(2);
  }
  std::int64_t value = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value, base);
  if (text.empty() || ec != std::errc() || ptr != end) return std::nullopt;
  return negative ? -value : value;
}

std::optional<double> ParseDouble(std::string_view text) {
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  double value = 0.0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (text.empty() || ec != std::errc() || ptr != end) return std::nullopt;
  return value;
}

/// The next path component of the keys under `prefix` ("" or "camera."), e.g. "tum" and
/// "source" for "camera.".
template <typename Owner>
std::vector<std::string> Children(const std::vector<KeyDef<Owner>>& defs,
                                  const std::string& prefix) {
  std::vector<std::string> names;
  for (const auto& def : defs) {
    const std::string& path = def.key.path;
    if (path.compare(0, prefix.size(), prefix) != 0) continue;
    std::string name = path.substr(prefix.size(), path.find('.', prefix.size()) - prefix.size());
    if (std::find(names.begin(), names.end(), name) == names.end()) names.push_back(name);
  }
  return names;
}

template <typename Owner>
bool IsSection(const std::vector<KeyDef<Owner>>& defs, const std::string& path) {
  return std::any_of(defs.begin(), defs.end(), [&](const auto& def) {
    return def.key.path.compare(0, path.size() + 1, path + ".") == 0;
  });
}

class Loader {
 public:
  explicit Loader(std::string file) : file_(std::move(file)) {}

  ConfigLoad Load(std::string_view text) {
    std::vector<YAML::Node> documents;
    try {
      documents = YAML::LoadAll(std::string(text));
    } catch (const YAML::Exception& e) {
      Error(e.mark.line >= 0 ? e.mark.line + 1 : 0, "", "YAML syntax: " + e.msg);
      return Finish();
    }
    if (documents.size() > 1) {
      Error(LineOf(documents[1]), "", "more than one YAML document; a configuration is one");
    }
    if (documents.empty() || documents.front().IsNull()) return Finish();
    const YAML::Node& root = documents.front();
    if (!root.IsMap()) {
      Error(LineOf(root), "",
            "expected a map of sections (daemon:, camera:, radars:, ...), found " + Found(root));
      return Finish();
    }
    std::set<std::string> given;
    WalkMap(root, "", "", "", detail::GetTable().global, &config_, &given);
    return Finish();
  }

  void Error(int line, std::string key, std::string message) {
    refused_.insert(key);
    errors_.push_back({file_, line, std::move(key), std::move(message)});
  }

  ConfigLoad Finish() {
    detail::CheckConsistency(config_, /*require_recorded_inputs=*/false,
                             [this](const std::string& key, const std::vector<std::string>& anchors,
                                    const std::string& message) {
                               // A value the walk refused kept its default: a conflict of that
                               // default with the rest is no news to the user.
                               if (refused_.contains(key)) return;
                               int line = 0;
                               for (const std::string& anchor : anchors) {
                                 if (const auto it = lines_.find(anchor); it != lines_.end()) {
                                   line = it->second;
                                   break;
                                 }
                               }
                               Error(line, key, message);
                             });
    std::stable_sort(errors_.begin(), errors_.end(),
                     [](const ConfigError& a, const ConfigError& b) { return a.line < b.line; });
    return ConfigLoad{std::move(config_), std::move(errors_)};
  }

 private:
  /// Matches the keys of `map` against `defs`. `prefix` is the path of the map relative to
  /// Owner ("" or "camera."), `display` the same for messages ("radars[1].serial."), `root` the
  /// display path of Owner itself ("" or "radars[1].").
  template <typename Owner>
  void WalkMap(const YAML::Node& map, const std::string& prefix, const std::string& display,
               const std::string& root, const std::vector<KeyDef<Owner>>& defs, Owner* owner,
               std::set<std::string>* given) {
    std::map<std::string, int> seen;
    for (const auto& entry : map) {
      const YAML::Node& key_node = entry.first;
      const YAML::Node& value = entry.second;
      const int line = LineOf(key_node);
      if (!key_node.IsScalar()) {
        Error(line, display, "a key must be a name, found " + Found(key_node));
        continue;
      }
      const std::string name = key_node.Scalar();
      const std::string path = prefix + name;
      const std::string shown = display + name;
      if (const auto [first, inserted] = seen.emplace(name, line); !inserted) {
        Error(line, shown,
              "duplicate key (first given at line " + std::to_string(first->second) + ")");
        continue;
      }
      lines_[shown] = line;
      const auto def = std::find_if(defs.begin(), defs.end(), [&](const auto& candidate) {
        return candidate.key.path == path;
      });
      if (def != defs.end()) {
        if (def->key.type == ConfigType::kRadarList) {
          if constexpr (std::is_same_v<Owner, DaemonConfig>) WalkRadars(value, line);
          continue;
        }
        if (std::optional<Value> parsed = Parse(def->key, value, shown, line)) {
          if (std::string problem = detail::CheckValue(*def, *parsed); !problem.empty()) {
            Error(line, shown, problem);
          } else {
            def->set(*owner, *parsed);
            given->insert(path);
          }
        }
        continue;
      }
      if (IsSection(defs, path)) {
        if (value.IsNull()) continue;
        if (!value.IsMap()) {
          Error(line, shown, "expected a section (a map of keys), found " + Found(value));
          continue;
        }
        WalkMap(value, path + ".", shown + ".", root, defs, owner, given);
        continue;
      }
      Error(line, shown, "unknown key" + Suggestion(defs, prefix, name, root));
    }
  }

  /// " (did you mean '...'?)" for a sibling a typo away, or for a key of the same name in
  /// another section; "" when nothing is close.
  template <typename Owner>
  static std::string Suggestion(const std::vector<KeyDef<Owner>>& defs, const std::string& prefix,
                                const std::string& name, const std::string& root) {
    if (const auto sibling = detail::Closest(name, Children(defs, prefix))) {
      return " (did you mean '" + root + prefix + *sibling + "'?)";
    }
    for (const auto& def : defs) {
      // Every path and every section on it, matched by its last component.
      const std::string& path = def.key.path;
      for (std::size_t end = path.find('.'); true; end = path.find('.', end + 1)) {
        const std::string candidate = path.substr(0, end);
        const std::size_t dot = candidate.rfind('.');
        const std::string last = dot == std::string::npos ? candidate : candidate.substr(dot + 1);
        if (last == name || (name.size() > 3 && detail::EditDistance(last, name) == 1)) {
          return " (did you mean '" + root + candidate + "'?)";
        }
        if (end == std::string::npos) break;
      }
    }
    return "";
  }

  void WalkRadars(const YAML::Node& node, int line) {
    if (node.IsNull()) {
      config_.radars.clear();  // CheckConsistency reports the empty list at this line
      return;
    }
    if (!node.IsSequence()) {
      Error(line, "radars",
            "expected a list of radar sections ('- name: ...'), found " + Found(node));
      return;
    }
    const auto& defs = detail::GetTable().radar;
    config_.radars.clear();
    for (std::size_t i = 0; i < node.size(); ++i) {
      const YAML::Node item = node[i];
      const std::string shown = "radars[" + std::to_string(i) + "]";
      const int item_line = item.IsNull() ? line : LineOf(item);
      lines_[shown] = item_line;
      RadarConfig radar;
      radar.name.clear();  // required: never the default's name
      std::set<std::string> given;
      if (item.IsMap()) {
        WalkMap(item, "", shown + ".", shown + ".", defs, &radar, &given);
      } else if (!item.IsNull()) {
        Error(item_line, shown, "expected a radar section (a map of keys), found " + Found(item));
        config_.radars.push_back(std::move(radar));
        continue;
      }
      for (const auto& def : defs) {
        if (def.key.required && !given.contains(def.key.path) &&
            !lines_.contains(shown + "." + def.key.path)) {
          Error(item_line, shown + "." + def.key.path, "required key missing");
        }
      }
      config_.radars.push_back(std::move(radar));
    }
  }

  /// The node as a value of the key's type, or nullopt after reporting why it is not one.
  std::optional<Value> Parse(const ConfigKey& key, const YAML::Node& node, const std::string& shown,
                             int line) {
    if (node.IsNull() && key.nullable) return Value(std::monostate{});
    switch (key.type) {
      case ConfigType::kBool:
        if (IsPlainScalar(node)) {
          const std::string& text = node.Scalar();
          if (text == "true" || text == "True" || text == "TRUE") return Value(true);
          if (text == "false" || text == "False" || text == "FALSE") return Value(false);
        }
        Error(line, shown, "expected true or false, found " + Found(node));
        return std::nullopt;
      case ConfigType::kInt:
        if (IsPlainScalar(node)) {
          if (const auto number = ParseInt(node.Scalar())) return Value(*number);
        }
        Error(line, shown, "expected an integer, found " + Found(node));
        return std::nullopt;
      case ConfigType::kDouble:
        if (IsPlainScalar(node)) {
          if (const auto number = ParseDouble(node.Scalar())) return Value(*number);
        }
        Error(line, shown, "expected a number, found " + Found(node));
        return std::nullopt;
      case ConfigType::kString:
      case ConfigType::kEnum:
        if (node.IsNull() && key.type == ConfigType::kString) return Value(std::string());
        if (node.IsScalar()) return Value(node.Scalar());
        Error(line, shown,
              std::string(key.type == ConfigType::kEnum ? "expected one of the names"
                                                        : "expected a string") +
                  ", found " + Found(node));
        return std::nullopt;
      case ConfigType::kDoubleList: {
        const std::string expected =
            "expected a list of " + std::to_string(key.list_size) + " numbers";
        if (!node.IsSequence()) {
          Error(line, shown,
                expected + (key.nullable ? " or null" : "") + ", found " + Found(node));
          return std::nullopt;
        }
        std::vector<double> list;
        bool ok = true;
        for (std::size_t i = 0; i < node.size(); ++i) {
          const YAML::Node element = node[i];
          const std::optional<double> number =
              IsPlainScalar(element) ? ParseDouble(element.Scalar()) : std::nullopt;
          if (!number) {
            Error(LineOf(element), shown,
                  "element " + std::to_string(i) + ": expected a number, found " + Found(element));
            ok = false;
            continue;
          }
          list.push_back(*number);
        }
        if (!ok) return std::nullopt;
        return Value(std::move(list));
      }
      case ConfigType::kRadarList:
        break;
    }
    return std::nullopt;
  }

  std::string file_;
  DaemonConfig config_;
  std::vector<ConfigError> errors_;
  /// Display paths of the values reported during the walk.
  std::set<std::string> refused_;
  /// Line of every key the file gives (by display path) and of every radar item ("radars[1]").
  std::map<std::string, int> lines_;
};

struct FileText {
  std::string text;
  std::optional<Error> error;
};

FileText ReadText(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    return {{}, Error{ErrorCode::kNotFound, path.string() + ": no such file"}};
  }
  if (std::filesystem::is_directory(path, ec)) {
    return {{}, Error{ErrorCode::kIoError, path.string() + ": is a directory, not a file"}};
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return {
        {},
        Error{ErrorCode::kIoError, path.string() + ": cannot open (" + std::strerror(errno) + ")"}};
  }
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) return {{}, Error{ErrorCode::kIoError, path.string() + ": read failed"}};
  return {buffer.str(), std::nullopt};
}

Result<DaemonConfig> ToResult(ConfigLoad load) {
  if (load.ok()) return std::move(load.config);
  std::string message = ToString(load.errors);
  if (!message.empty() && message.back() == '\n') message.pop_back();
  return Error{ErrorCode::kInvalidArgument, std::move(message)};
}

}  // namespace

ConfigLoad ReadDaemonConfigFromString(std::string_view text, std::string_view name) {
  return Loader(std::string(name)).Load(text);
}

ConfigLoad ReadDaemonConfig(const std::filesystem::path& path) {
  FileText file = ReadText(path);
  if (file.error) {
    ConfigLoad load;
    // The message already names the file.
    load.errors.push_back({"", 0, "", file.error->message});
    return load;
  }
  return ReadDaemonConfigFromString(file.text, path.string());
}

Result<DaemonConfig> LoadDaemonConfigFromString(std::string_view text, std::string_view name) {
  return ToResult(ReadDaemonConfigFromString(text, name));
}

Result<DaemonConfig> LoadDaemonConfig(const std::filesystem::path& path) {
  FileText file = ReadText(path);
  if (file.error) return *file.error;
  return ToResult(ReadDaemonConfigFromString(file.text, path.string()));
}

int CheckConfig(const std::filesystem::path& path, std::ostream& out) {
  const ConfigLoad load = ReadDaemonConfig(path);
  if (load.ok()) {
    out << path.string() << ": ok\n";
    return 0;
  }
  out << ToString(load.errors);
  return 1;
}

}  // namespace radcal::daemon
