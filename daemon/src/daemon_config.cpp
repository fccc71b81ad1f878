#include "radcal/daemon/daemon_config.hpp"

#include <string>

#include "config_table.hpp"
#include "enum_names.hpp"
#include "radcal/daemon/config_loader.hpp"

namespace radcal::daemon {

bool IsFrameSource(CameraSource source) {
  return source == CameraSource::kEuroc || source == CameraSource::kVideoFile ||
         source == CameraSource::kV4l2 || source == CameraSource::kGStreamer;
}

RecordedInputs RecordedInputsOf(const DaemonConfig& config) {
  const CameraSource camera = config.camera.source;
  std::size_t recorded = camera == CameraSource::kTum || camera == CameraSource::kEuroc ||
                                 camera == CameraSource::kVideoFile
                             ? 1
                             : 0;
  for (const RadarConfig& radar : config.radars) {
    if (radar.source == RadarSource::kReplay) ++recorded;
  }
  if (recorded == 0) return RecordedInputs::kNone;
  return recorded == config.radars.size() + 1 ? RecordedInputs::kAll : RecordedInputs::kMixed;
}

bool DaemonConfig::IsValid(std::string* error) const {
  const std::vector<ConfigError> errors = ValidateDaemonConfig(*this);
  if (error != nullptr) *error = ToString(errors);
  return errors.empty();
}

namespace {

template <typename Owner>
void DescribeKey(const detail::KeyDef<Owner>& def, const std::string& path, const Owner& config,
                 const Owner& defaults, std::string* out) {
  const detail::Value value = def.get(config);
  const detail::Value default_value = def.get(defaults);
  *out += path + " = " + detail::FormatValue(value, def.key.hex_digits);
  if (value != default_value) {
    *out += "  (default: " + detail::FormatValue(default_value, def.key.hex_digits) + ")";
  }
  *out += "\n";
}

}  // namespace

std::string Describe(const DaemonConfig& config) {
  const detail::Table& table = detail::GetTable();
  const DaemonConfig defaults;
  const RadarConfig radar_defaults;
  std::string out;
  for (const auto& def : table.global) {
    if (def.key.type != ConfigType::kRadarList) {
      DescribeKey(def, def.key.path, config, defaults, &out);
      continue;
    }
    out += "radars = " + std::to_string(config.radars.size()) + "\n";
    for (std::size_t i = 0; i < config.radars.size(); ++i) {
      for (const auto& radar_def : table.radar) {
        DescribeKey(radar_def, "radars[" + std::to_string(i) + "]." + radar_def.key.path,
                    config.radars[i], radar_defaults, &out);
      }
    }
  }
  return out;
}

const char* ToString(LogLevel level) {
  return detail::NameOf(level);
}
const char* ToString(CameraSource source) {
  return detail::NameOf(source);
}
const char* ToString(CameraPoseMode mode) {
  return detail::NameOf(mode);
}
const char* ToString(RadarSource source) {
  return detail::NameOf(source);
}
const char* ToString(SerialFraming framing) {
  return detail::NameOf(framing);
}
const char* ToString(CanMode mode) {
  return detail::NameOf(mode);
}
const char* ToString(ReplayFormat format) {
  return detail::NameOf(format);
}
const char* ToString(ReplayPace pace) {
  return detail::NameOf(pace);
}
const char* ToString(EgoVelocityModel model) {
  return detail::NameOf(model);
}
const char* ToString(EgoVelocityFit fit) {
  return detail::NameOf(fit);
}
const char* ToString(RadarResidual residual) {
  return detail::NameOf(residual);
}
const char* ToString(DriftPolicy policy) {
  return detail::NameOf(policy);
}

}  // namespace radcal::daemon
