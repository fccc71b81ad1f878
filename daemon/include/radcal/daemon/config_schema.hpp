// The schema of radcald's configuration: every key of the YAML file declared once, with its type,
// default, allowed range or choices, unit and a one-line description.
//
// As in Cyclone DDS, one table drives everything that knows about keys: the loader fills a
// DaemonConfig from it and reports unknown keys, wrong types and out-of-range values from it;
// Describe() prints a configuration from it; and a test holds the shipped config/radcald.yaml
// against it (every key with its default and a comment, nothing else). A key's default is not
// written in the table: it is read from a default-constructed DaemonConfig, whose member
// initialisers are the only place a default is declared.
//
// Paths are the YAML paths joined by dots ("window.length_s"). The radar list is the key "radars"
// of type kRadarList; the keys of one radar section follow it as "radars[].name",
// "radars[].serial.device", ...; their default is the one radar of the default configuration.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace radcal::daemon {

enum class ConfigType {
  kBool,        // true | false
  kInt,         // decimal or 0x hexadecimal
  kDouble,      // any finite number
  kString,      // any scalar; null reads as ""
  kEnum,        // one of `choices`
  kDoubleList,  // exactly `list_size` numbers, e.g. [1, 0, 0, 0]
  kRadarList,   // a list of radar sections (only "radars")
};

/// "bool", "int", "double", "string", "enum", "list of numbers", "list of radar sections".
const char* ToString(ConfigType type);

struct ConfigKey {
  std::string path;
  ConfigType type = ConfigType::kString;
  /// The default as it is written in YAML: 60, 0.25, true, "", null, auto, 0x000.
  std::string default_yaml;
  /// Allowed range of kInt and kDouble values (and of each kDoubleList element when set).
  std::optional<double> min;
  std::optional<double> max;
  bool min_exclusive = false;
  bool max_exclusive = false;
  /// kEnum: the allowed names.
  std::vector<std::string> choices;
  /// kDoubleList: the number of elements.
  std::size_t list_size = 0;
  /// null is allowed and means "not given".
  bool nullable = false;
  /// Every radar section must give it (radar keys only).
  bool required = false;
  /// kInt values written in hexadecimal with this many digits (0x000); 0: decimal.
  int hex_digits = 0;
  /// "s", "m", "deg", "m/s", "dB", ...; empty for unitless keys.
  std::string unit;
  std::string description;

  /// "[1, 3600]", "(0, 1)"; empty when the key has no range.
  std::string RangeText() const;
};

/// Every key in file order: daemon, camera, radars (then the radar keys), window, monitor,
/// recalibration, acceptance, drift, queues.
const std::vector<ConfigKey>& DaemonConfigSchema();

}  // namespace radcal::daemon
