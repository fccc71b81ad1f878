#include "radar_log_options.hpp"

namespace radcal::cli {

void AppendRadarLogOptionSpecs(const std::string& format_option, const std::string& topic_option,
                               std::vector<OptionSpec>* specs) {
  specs->push_back({format_option, "FORMAT",
                    "auto | csv | ti-uart | ti-chunks | candump | rosbag (default auto)"});
  specs->push_back({topic_option, "T", "rosbag: the PointCloud2 topic (default: the only one)"});
}

Result<replay::RadarLogOptions> ParseRadarLogOptions(const CommandLine& command_line,
                                                     const std::string& format_option,
                                                     const std::string& topic_option) {
  replay::RadarLogOptions options;
  const auto format_name = command_line.String(format_option, "auto");
  if (!format_name.ok()) return format_name.error();
  const auto format = replay::RadarLogFormatFromString(*format_name);
  if (!format) {
    return Error{ErrorCode::kInvalidArgument,
                 "unknown " + format_option + " '" + *format_name +
                     "' (auto, csv, ti-uart, ti-chunks, candump, rosbag)"};
  }
  options.format = *format;
  if (auto topic = command_line.Value(topic_option)) options.rosbag_topic = *topic;
  return options;
}

}  // namespace radcal::cli
