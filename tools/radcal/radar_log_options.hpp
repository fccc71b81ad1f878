// The radar-input options shared by the commands that read a recorded radar log
// (decode, ego-velocity, calibrate): format and ROS topic, declared and parsed in one place.
#pragma once

#include <string>
#include <vector>

#include "command_line.hpp"
#include "radcal/replay/radar_log.hpp"

namespace radcal::cli {

/// Adds `format_option` (auto|csv|ti-uart|ti-chunks|candump|rosbag) and `topic_option`.
void AppendRadarLogOptionSpecs(const std::string& format_option, const std::string& topic_option,
                               std::vector<OptionSpec>* specs);

Result<replay::RadarLogOptions> ParseRadarLogOptions(const CommandLine& command_line,
                                                     const std::string& format_option,
                                                     const std::string& topic_option);

}  // namespace radcal::cli
