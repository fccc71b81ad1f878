// The schema's table with its accessors: for each key, how to read its value from a
// DaemonConfig (or from one RadarConfig) and how to write it back, plus the checks every value
// of the key must pass. Private to the configuration code; ConfigKey (config_schema.hpp) is the
// public face of each entry.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <variant>
#include <vector>

#include "radcal/daemon/config_schema.hpp"
#include "radcal/daemon/daemon_config.hpp"

namespace radcal::daemon::detail {

/// A key's value: null (monostate, nullable keys only), bool, int, double, string (also enum
/// names), or a list of numbers.
using Value =
    std::variant<std::monostate, bool, std::int64_t, double, std::string, std::vector<double>>;

template <typename Owner>
struct KeyDef {
  /// `key.path` is relative to Owner: "window.length_s" for DaemonConfig, "serial.device" for
  /// RadarConfig.
  ConfigKey key;
  std::function<Value(const Owner&)> get;
  std::function<void(Owner&, const Value&)> set;
  /// A check beyond type, range and choices; returns the problem or "".
  std::function<std::string(const Value&)> check;
};

struct Table {
  /// Top-level keys in file order; the entry of type kRadarList stands for the radar list and
  /// has no accessors.
  std::vector<KeyDef<DaemonConfig>> global;
  std::vector<KeyDef<RadarConfig>> radar;
  /// global with the radar keys after "radars", their paths prefixed "radars[].".
  std::vector<ConfigKey> keys;
};

const Table& GetTable();

/// The value as YAML text: null, true, 60, 0.25, 0x100, "", /var/lib/radcald, [1, 0, 0, 0].
std::string FormatValue(const Value& value, int hex_digits = 0);

/// Range, choices, list size and the key's own check; "" when the value is fine.
template <typename Owner>
std::string CheckValue(const KeyDef<Owner>& def, const Value& value);

}  // namespace radcal::daemon::detail
