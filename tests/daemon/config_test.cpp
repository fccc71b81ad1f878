// radcald's configuration: the defaults, the values a file sets, every kind of error with its
// line, several errors at once, the shipped files, and the shipped radcald.yaml against the
// schema.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "radcal/daemon/config_loader.hpp"
#include "radcal/daemon/config_schema.hpp"
#include "radcal/daemon/daemon_config.hpp"
#include "temp_folder.hpp"

namespace radcal::daemon {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::IsEmpty;

const std::filesystem::path kConfigDir = std::filesystem::path(RADCAL_SOURCE_DIR) / "config";

/// The errors of `text` as "LINE: key: message" strings (file name left out).
std::vector<std::string> ErrorsOf(const std::string& text) {
  const ConfigLoad load = ReadDaemonConfigFromString(text, "t.yaml");
  std::vector<std::string> lines;
  for (const ConfigError& error : load.errors) {
    EXPECT_EQ(error.file, "t.yaml");
    lines.push_back(std::to_string(error.line) + ": " + error.key + ": " + error.message);
  }
  return lines;
}

DaemonConfig Load(const std::string& text) {
  Result<DaemonConfig> config = LoadDaemonConfigFromString(text, "t.yaml");
  EXPECT_TRUE(config.ok()) << (config.ok() ? "" : config.error().message);
  return config.ok() ? *config : DaemonConfig{};
}

std::string ReadFile(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// --- defaults -------------------------------------------------------------------------------

TEST(DaemonConfigTest, DefaultsAreValid) {
  const DaemonConfig defaults;
  EXPECT_THAT(ValidateDaemonConfig(defaults), IsEmpty());
  std::string why = "unchanged";
  EXPECT_TRUE(defaults.IsValid(&why));
  EXPECT_EQ(why, "");
  ASSERT_EQ(defaults.radars.size(), 1u);
  EXPECT_EQ(defaults.radars[0].name, "radar0");
  EXPECT_EQ(defaults.radars[0].source, RadarSource::kReplay);
  EXPECT_EQ(defaults.camera.source, CameraSource::kTum);
}

TEST(DaemonConfigTest, EmptyFileAndCommentsOnlyGiveTheDefaults) {
  EXPECT_EQ(Load(""), DaemonConfig{});
  EXPECT_EQ(Load("# nothing but a comment\n\n"), DaemonConfig{});
  EXPECT_EQ(Load("daemon:\ncamera:\n"), DaemonConfig{});  // empty sections
}

TEST(DaemonConfigTest, DefaultsLeaveTheRecordedInputsToTheCommandLine) {
  DaemonConfig config;
  std::vector<std::string> keys;
  for (const ConfigError& error : ValidateDaemonConfig(config, {.require_recorded_inputs = true})) {
    EXPECT_EQ(error.line, 0);
    keys.push_back(error.key);
  }
  EXPECT_THAT(keys, ElementsAre("camera.tum.file", "radars[0].replay.file"));
  config.camera.tum.file = "poses.txt";
  config.radars[0].replay.file = "radar.log";
  EXPECT_THAT(ValidateDaemonConfig(config, {.require_recorded_inputs = true}), IsEmpty());
}

// --- values ---------------------------------------------------------------------------------

TEST(DaemonConfigTest, ReadsEveryKindOfValue) {
  const DaemonConfig config = Load(R"(
daemon:
  log_level: debug
  sd_notify: false
  worker_nice: -5
  state_dir: "/tmp/radcald state"
window:
  length_s: 30
  knot_spacing_s: 0.05
recalibration:
  residual: ego-velocity
drift:
  policy: hold
radars:
  - name: front
    source: can
    can:
      interface: can1
      sensor_offset: 0x200
      mode: classic
    ego_velocity:
      doppler_sigma_mps: 0.07
    initial:
      quaternion_wxyz: [1, 0, 0, 0]
      translation_m: [0.1, -0.05, 0.02]
      time_offset_s: -0.012
      prior_sigma:
        rotation_deg: 5
  - name: rear
    source: serial
    serial:
      device: /dev/ttyUSB0
      baud_rate: 115200
)");
  EXPECT_EQ(config.daemon.log_level, LogLevel::kDebug);
  EXPECT_FALSE(config.daemon.sd_notify);
  EXPECT_EQ(config.daemon.worker_nice, -5);
  EXPECT_EQ(config.daemon.state_dir, "/tmp/radcald state");
  EXPECT_EQ(config.window.length, std::chrono::seconds(30));
  EXPECT_EQ(config.window.knot_spacing, std::chrono::milliseconds(50));
  EXPECT_EQ(config.recalibration.residual, RadarResidual::kEgoVelocity);
  EXPECT_EQ(config.drift.policy, DriftPolicy::kHold);
  ASSERT_EQ(config.radars.size(), 2u);
  const RadarConfig& front = config.radars[0];
  EXPECT_EQ(front.name, "front");
  EXPECT_EQ(front.source, RadarSource::kCan);
  EXPECT_EQ(front.can.interface, "can1");
  EXPECT_EQ(front.can.sensor_offset, 0x200u);
  EXPECT_EQ(front.can.mode, CanMode::kClassic);
  EXPECT_EQ(front.ego_velocity.doppler_sigma_mps, 0.07);
  ASSERT_TRUE(front.initial.quaternion_wxyz);
  EXPECT_EQ(*front.initial.quaternion_wxyz, (std::array<double, 4>{1, 0, 0, 0}));
  EXPECT_EQ(*front.initial.translation_m, (std::array<double, 3>{0.1, -0.05, 0.02}));
  EXPECT_EQ(front.initial.time_offset_s, -0.012);
  EXPECT_EQ(front.initial.prior_rotation_sigma_deg, 5.0);
  EXPECT_FALSE(front.initial.prior_translation_sigma_m);
  // Keys a radar section leaves out keep their defaults.
  EXPECT_EQ(front.replay.pace, ReplayPace::kRecorded);
  const RadarConfig& rear = config.radars[1];
  EXPECT_EQ(rear.serial.device, "/dev/ttyUSB0");
  EXPECT_EQ(rear.serial.baud_rate, 115200u);
  EXPECT_FALSE(rear.ego_velocity.doppler_sigma_mps);
  // Sections the file does not name keep their defaults.
  EXPECT_EQ(config.acceptance, AcceptanceSection{});
  EXPECT_EQ(config.camera, CameraSection{});
}

TEST(DaemonConfigTest, NullClearsAnOptionalValueAndEmptiesAString) {
  const DaemonConfig config = Load(
      "radars:\n"
      "  - name: a\n"
      "    source: replay\n"
      "    replay:\n"
      "      topic:\n"
      "    ego_velocity:\n"
      "      doppler_sigma_mps: null\n");
  EXPECT_EQ(config.radars[0].replay.topic, "");
  EXPECT_FALSE(config.radars[0].ego_velocity.doppler_sigma_mps);
}

// --- every kind of error, with its line -------------------------------------------------------

TEST(DaemonConfigErrorTest, UnknownKeySuggestsTheCloseName) {
  EXPECT_THAT(ErrorsOf("window:\n  lenght_s: 30\n"),
              ElementsAre("2: window.lenght_s: unknown key (did you mean 'window.length_s'?)"));
  EXPECT_THAT(ErrorsOf("radar:\n  - name: a\n"),
              ElementsAre("1: radar: unknown key (did you mean 'radars'?)"));
}

TEST(DaemonConfigErrorTest, UnknownKeySuggestsTheSameNameInAnotherSection) {
  EXPECT_THAT(
      ErrorsOf("window:\n  cooldown_s: 5\n"),
      ElementsAre("2: window.cooldown_s: unknown key (did you mean 'recalibration.cooldown_s'?)"));
  EXPECT_THAT(ErrorsOf("radars:\n"
                       "  - name: a\n"
                       "    source: serial\n"
                       "    device: /dev/ttyUSB0\n"),
              ElementsAre("3: radars[0].serial.device: required when source is serial",
                          "4: radars[0].device: unknown key (did you mean "
                          "'radars[0].serial.device'?)"));
}

TEST(DaemonConfigErrorTest, UnknownKeyFarFromEveryNameHasNoSuggestion) {
  EXPECT_THAT(ErrorsOf("daemon:\n  log_level: info\nzzzzzz: 1\n"),
              ElementsAre("3: zzzzzz: unknown key"));
}

TEST(DaemonConfigErrorTest, DuplicateKey) {
  EXPECT_THAT(ErrorsOf("window:\n  length_s: 30\n  length_s: 40\n"),
              ElementsAre("3: window.length_s: duplicate key (first given at line 2)"));
}

TEST(DaemonConfigErrorTest, WrongTypes) {
  EXPECT_THAT(ErrorsOf("daemon:\n  sd_notify: yes\n"),
              ElementsAre("2: daemon.sd_notify: expected true or false, found 'yes'"));
  EXPECT_THAT(ErrorsOf("daemon:\n  worker_nice: 1.5\n"),
              ElementsAre("2: daemon.worker_nice: expected an integer, found '1.5'"));
  EXPECT_THAT(ErrorsOf("window:\n  length_s: \"30\"\n"),
              ElementsAre("2: window.length_s: expected a number, found the quoted string "
                          "\"30\""));
  EXPECT_THAT(ErrorsOf("window:\n  length_s: [30]\n"),
              ElementsAre("2: window.length_s: expected a number, found a list"));
  EXPECT_THAT(ErrorsOf("window: 30\n"),
              ElementsAre("1: window: expected a section (a map of keys), found '30'"));
  EXPECT_THAT(ErrorsOf("daemon:\n  state_dir: {a: 1}\n"),
              ElementsAre("2: daemon.state_dir: expected a string, found a map"));
  EXPECT_THAT(ErrorsOf("radars:\n  name: a\n"),
              ElementsAre("1: radars: expected a list of radar sections ('- name: ...'), found "
                          "a map"));
  EXPECT_THAT(ErrorsOf("radars:\n"
                       "  - name: a\n"
                       "    source: replay\n"
                       "    initial:\n"
                       "      quaternion_wxyz: [1, 0, 0]\n"
                       "      translation_m: [0, x, 0]\n"),
              ElementsAre("5: radars[0].initial.quaternion_wxyz: expected 4 numbers, found 3",
                          "6: radars[0].initial.translation_m: element 1: expected a number, "
                          "found 'x'"));
}

TEST(DaemonConfigErrorTest, OutOfRange) {
  EXPECT_THAT(ErrorsOf("window:\n  length_s: 7200\n"),
              ElementsAre("2: window.length_s: 7200 is out of range [1, 3600] s"));
  EXPECT_THAT(ErrorsOf("drift:\n  significance: 1\n"),
              ElementsAre("2: drift.significance: 1 is out of range (0, 1)"));
  EXPECT_THAT(ErrorsOf("daemon:\n  worker_nice: 20\n"),
              ElementsAre("2: daemon.worker_nice: 20 is out of range [-20, 19]"));
  EXPECT_THAT(ErrorsOf("radars:\n"
                       "  - name: a\n"
                       "    source: can\n"
                       "    can:\n"
                       "      sensor_offset: 0x800\n"),
              ElementsAre("5: radars[0].can.sensor_offset: 0x800 is out of range [0x000, 0x700]"));
  EXPECT_THAT(ErrorsOf("radars:\n"
                       "  - name: a\n"
                       "    source: can\n"
                       "    can:\n"
                       "      sensor_offset: 0x180\n"),
              ElementsAre("5: radars[0].can.sensor_offset: 0x180 is not a multiple of 0x100"));
  EXPECT_THAT(ErrorsOf("radars:\n"
                       "  - name: a\n"
                       "    source: serial\n"
                       "    serial:\n"
                       "      device: /dev/ttyACM1\n"
                       "      baud_rate: 3125000\n"),
              ElementsAre(HasSubstr("6: radars[0].serial.baud_rate: 3125000 is not a rate termios "
                                    "can set (50, 75, ")));
  EXPECT_THAT(ErrorsOf("daemon:\n  state_dir: var/lib/radcald\n"),
              ElementsAre("2: daemon.state_dir: must be an absolute path, got 'var/lib/radcald'"));
}

TEST(DaemonConfigErrorTest, BadEnumValue) {
  EXPECT_THAT(ErrorsOf("daemon:\n  log_level: verbose\n"),
              ElementsAre("2: daemon.log_level: 'verbose' is not one of trace, debug, info, warn, "
                          "error, critical, off"));
  EXPECT_THAT(ErrorsOf("radars:\n  - name: a\n    source: seriall\n"),
              ElementsAre("3: radars[0].source: 'seriall' is not one of serial, can, replay (did "
                          "you mean 'serial'?)"));
}

TEST(DaemonConfigErrorTest, RecordedAndLiveInputsAreNotMixedInTheConfigurationThatRuns) {
  DaemonConfig config;
  config.radars[0].source = RadarSource::kSerial;
  config.radars[0].serial.device = "/dev/ttyACM1";
  config.camera.tum.file = "/data/camera_tum.txt";
  std::vector<std::string> errors;
  for (const ConfigError& error : ValidateDaemonConfig(config, {.require_recorded_inputs = true})) {
    errors.push_back(error.ToString());
  }
  EXPECT_THAT(errors, ElementsAre(HasSubstr("camera.source: is tum: recorded and live sources are "
                                            "mixed")));
  // A file read for a replay may leave its sources to the command line.
  EXPECT_THAT(ValidateDaemonConfig(config), IsEmpty());
  config.camera.source = CameraSource::kLcm;
  EXPECT_THAT(ValidateDaemonConfig(config, {.require_recorded_inputs = true}), IsEmpty());
}

TEST(DaemonConfigErrorTest, MissingRequiredKeys) {
  EXPECT_THAT(ErrorsOf("radars:\n"
                       "  - source: replay\n"
                       "  - name: b\n"),
              ElementsAre("2: radars[0].name: required key missing",
                          "3: radars[1].source: required key missing"));
  EXPECT_THAT(ErrorsOf("radars:\n"), ElementsAre("1: radars: needs at least one radar"));
  EXPECT_THAT(ErrorsOf("radars: []\n"), ElementsAre("1: radars: needs at least one radar"));
}

TEST(DaemonConfigErrorTest, InvalidAndDuplicateRadarNames) {
  EXPECT_THAT(ErrorsOf("radars:\n"
                       "  - name: front\n"
                       "    source: replay\n"
                       "  - name: Front Left\n"
                       "    source: replay\n"
                       "  - source: replay\n"
                       "    name: front\n"),
              ElementsAre("4: radars[1].name: 'Front Left' may only contain a-z, 0-9, '_' and '-'",
                          "7: radars[2].name: duplicate radar name 'front' (also radars[0])"));
}

TEST(DaemonConfigErrorTest, ConflictingChoices) {
  // A serial radar without a device: placed at its source.
  EXPECT_THAT(ErrorsOf("radars:\n  - name: a\n    source: serial\n"),
              ElementsAre("3: radars[0].serial.device: required when source is serial"));
  // Two radars with one offset on one bus; on two buses the same offset is fine.
  const std::string two_can_radars =
      "radars:\n"
      "  - name: a\n"
      "    source: can\n"
      "  - name: b\n"
      "    source: can\n"
      "    can:\n"
      "      interface: %s\n";
  const auto with_interface = [&](const std::string& interface) {
    std::string text = two_can_radars;
    return text.replace(text.find("%s"), 2, interface);
  };
  EXPECT_THAT(ErrorsOf(with_interface("can0")),
              ElementsAre("7: radars[1].can.sensor_offset: radars[0] already uses sensor offset "
                          "0x000 on can0; radars on one bus need distinct offsets"));
  EXPECT_THAT(ErrorsOf(with_interface("can1")), IsEmpty());
  // Two serial radars on one port.
  EXPECT_THAT(ErrorsOf("radars:\n"
                       "  - {name: a, source: serial, serial: {device: /dev/ttyUSB0}}\n"
                       "  - {name: b, source: serial, serial: {device: /dev/ttyUSB0}}\n"),
              ElementsAre("3: radars[1].serial.device: radars[0] already reads /dev/ttyUSB0"));
  // Monocular visual odometry cannot be metric; frames need intrinsics.
  EXPECT_THAT(ErrorsOf("camera:\n"
                       "  source: v4l2\n"
                       "  metric: true\n"
                       "  v4l2:\n"
                       "    device: /dev/video0\n"),
              ElementsAre("2: camera.intrinsics: required when camera.source is v4l2 (frames "
                          "need the camera's intrinsics)",
                          "3: camera.metric: monocular visual odometry (camera.mode vo) has an "
                          "unknown scale: set camera.metric false, or use a chessboard or "
                          "apriltag mode"));
  // A chessboard symmetric under a half turn.
  EXPECT_THAT(
      ErrorsOf("camera:\n"
               "  source: euroc\n"
               "  mode: chessboard\n"
               "  intrinsics: cam.yaml\n"
               "  chessboard:\n"
               "    inner_corners_x: 7\n"
               "    inner_corners_y: 5\n"),
      ElementsAre(HasSubstr("7: camera.chessboard.inner_corners_y: one of inner_corners_x (7) "
                            "and inner_corners_y (5) must be odd and the other even")));
  // Ranges that must be ordered.
  EXPECT_THAT(ErrorsOf("acceptance:\n  min_radar_whitened_rms: 3\n"),
              ElementsAre("2: acceptance.max_radar_whitened_rms: must be above "
                          "acceptance.min_radar_whitened_rms (3)"));
  EXPECT_THAT(
      ErrorsOf("monitor:\n  min_span_s: 1\nwindow:\n  length_s: 1\n  knot_spacing_s: 0.5\n"),
      ElementsAre("5: window.knot_spacing_s: must be at most a quarter of "
                  "window.length_s (1)"));
  EXPECT_THAT(ErrorsOf("window:\n  length_s: 10\n"),
              ElementsAre("2: monitor.min_span_s: must not exceed window.length_s (10)"));
  EXPECT_THAT(ErrorsOf("radars:\n"
                       "  - name: a\n"
                       "    source: serial\n"
                       "    serial: {device: /dev/ttyUSB0, framing: people-counting, "
                       "refine_stamps: true}\n"),
              ElementsAre("4: radars[0].serial.refine_stamps: People Counting frames carry no "
                          "timeCpuCycles counter to refine stamps from"));
}

TEST(DaemonConfigErrorTest, InitialCalibrationConflicts) {
  const auto radar = [](const std::string& initial) {
    return "radars:\n  - name: a\n    source: replay\n    initial:\n" + initial;
  };
  EXPECT_THAT(ErrorsOf(radar("      quaternion_wxyz: [1, 0, 0, 0]\n")),
              ElementsAre("5: radars[0].initial.translation_m: required with "
                          "initial.quaternion_wxyz"));
  EXPECT_THAT(ErrorsOf(radar("      file: factory.json\n"
                             "      time_offset_s: 0.01\n")),
              ElementsAre("5: radars[0].initial.file: give the initial calibration as a file or "
                          "inline, not both"));
  EXPECT_THAT(ErrorsOf(radar("      time_offset_s: 0.01\n")),
              ElementsAre("5: radars[0].initial.time_offset_s: needs the inline extrinsic "
                          "(initial.quaternion_wxyz and initial.translation_m)"));
  EXPECT_THAT(ErrorsOf(radar("      prior_sigma:\n        translation_m: 0.1\n")),
              ElementsAre("6: radars[0].initial.prior_sigma.translation_m: a prior needs an "
                          "initial calibration (initial.file or the inline values)"));
  EXPECT_THAT(ErrorsOf(radar("      quaternion_wxyz: [0.9, 0, 0, 0]\n"
                             "      translation_m: [0, 0, 0]\n")),
              ElementsAre("5: radars[0].initial.quaternion_wxyz: norm 0.9 is not within 1e-3 "
                          "of 1"));
  EXPECT_THAT(ErrorsOf(radar("      file: factory.json\n"
                             "      prior_sigma: {rotation_deg: 2, translation_m: 0.05}\n")),
              IsEmpty());
}

TEST(DaemonConfigErrorTest, YamlSyntaxAndShape) {
  EXPECT_THAT(ErrorsOf("window:\n  length_s: [30\ndrift:\n"),
              ElementsAre(HasSubstr(": : YAML syntax: ")));
  const ConfigLoad broken = ReadDaemonConfigFromString("window:\n  length_s: [30\n", "t.yaml");
  ASSERT_EQ(broken.errors.size(), 1u);
  EXPECT_GT(broken.errors[0].line, 0);
  EXPECT_THAT(ErrorsOf("- a\n- b\n"),
              ElementsAre("1: : expected a map of sections (daemon:, camera:, radars:, ...), "
                          "found a list"));
  EXPECT_THAT(ErrorsOf("window: {length_s: 30}\n---\nwindow: {length_s: 40}\n"),
              ElementsAre(HasSubstr(": more than one YAML document")));
}

TEST(DaemonConfigErrorTest, EveryErrorOfAFileIsReportedInLineOrder) {
  const std::string text =
      "daemon:\n"                    // 1
      "  log_level: loud\n"          // 2  bad enum
      "  worker_nice: 99\n"          // 3  out of range
      "camera:\n"                    // 4
      "  sorce: tum\n"               // 5  unknown key
      "radars:\n"                    // 6
      "  - name: front\n"            // 7
      "    source: serial\n"         // 8  no device
      "  - name: front\n"            // 9  duplicate name
      "    source: replay\n"         // 10
      "    replay: {speed: fast}\n"  // 11 wrong type
      "  - source: can\n"            // 12 no name
      "window:\n"                    // 13
      "  length_s: 60\n"             // 14
      "  length_s: 61\n";            // 15 duplicate key
  const std::vector<std::string> errors = ErrorsOf(text);
  std::vector<int> lines;
  for (const std::string& error : errors) lines.push_back(std::stoi(error));
  EXPECT_THAT(lines, ElementsAre(2, 3, 5, 8, 9, 11, 12, 15)) << ::testing::PrintToString(errors);

  // The Result carries all of them, one per line, each with the file name.
  const Result<DaemonConfig> result = LoadDaemonConfigFromString(text, "radcald.yaml");
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(std::count(result.error().message.begin(), result.error().message.end(), '\n'), 7);
  EXPECT_THAT(result.error().message, HasSubstr("radcald.yaml:5: camera.sorce: unknown key"));
}

TEST(DaemonConfigErrorTest, ValidatingInMemoryNamesTheKeyWithoutALine) {
  DaemonConfig config;
  config.radars[0].name = "Front";
  config.radars.push_back(config.radars[0]);
  config.radars[1].name = "rear";
  config.radars[1].source = RadarSource::kSerial;
  config.window.length = std::chrono::hours(2);
  std::vector<std::string> errors;
  for (const ConfigError& error : ValidateDaemonConfig(config)) errors.push_back(error.ToString());
  EXPECT_THAT(errors, ElementsAre("window.length_s: 7200 is out of range [1, 3600] s",
                                  "radars[0].name: 'Front' may only contain a-z, 0-9, '_' and '-'",
                                  "radars[1].serial.device: required when source is serial"));
  std::string why;
  EXPECT_FALSE(config.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("radars[1].serial.device"));
}

// --- files ----------------------------------------------------------------------------------

TEST(DaemonConfigFileTest, ShippedDefaultFileIsTheDefaults) {
  const Result<DaemonConfig> config = LoadDaemonConfig(kConfigDir / "radcald.yaml");
  ASSERT_TRUE(config.ok()) << config.error().message;
  EXPECT_EQ(*config, DaemonConfig{});
}

TEST(DaemonConfigFileTest, SerialRadarWithV4l2VisualOdometryExampleLoads) {
  const Result<DaemonConfig> config =
      LoadDaemonConfig(kConfigDir / "examples" / "serial-radar-v4l2-vo.yaml");
  ASSERT_TRUE(config.ok()) << config.error().message;
  EXPECT_THAT(ValidateDaemonConfig(*config, {.require_recorded_inputs = true}), IsEmpty());
  EXPECT_EQ(config->camera.source, CameraSource::kV4l2);
  EXPECT_EQ(config->camera.mode, CameraPoseMode::kVo);
  EXPECT_FALSE(config->camera.metric);
  EXPECT_FALSE(config->camera.v4l2.device.empty());
  EXPECT_FALSE(config->camera.intrinsics.empty());
  ASSERT_EQ(config->radars.size(), 1u);
  EXPECT_EQ(config->radars[0].source, RadarSource::kSerial);
  EXPECT_FALSE(config->radars[0].serial.device.empty());
}

TEST(DaemonConfigFileTest, CanFdRadarWithLcmPosesExampleLoads) {
  const Result<DaemonConfig> config =
      LoadDaemonConfig(kConfigDir / "examples" / "canfd-radar-lcm-poses.yaml");
  ASSERT_TRUE(config.ok()) << config.error().message;
  EXPECT_THAT(ValidateDaemonConfig(*config, {.require_recorded_inputs = true}), IsEmpty());
  EXPECT_EQ(config->camera.source, CameraSource::kLcm);
  EXPECT_TRUE(config->camera.metric);
  ASSERT_GE(config->radars.size(), 1u);
  EXPECT_EQ(config->radars[0].source, RadarSource::kCan);
  EXPECT_EQ(config->radars[0].can.mode, CanMode::kFd);
}

TEST(DaemonConfigFileTest, LoadReportsAMissingFile) {
  const Result<DaemonConfig> config = LoadDaemonConfig(kConfigDir / "no-such-file.yaml");
  ASSERT_FALSE(config.ok());
  EXPECT_EQ(config.error().code, ErrorCode::kNotFound);
  EXPECT_THAT(config.error().message, HasSubstr("no-such-file.yaml: no such file"));
}

TEST(DaemonConfigFileTest, CheckConfigPrintsOkOrEveryError) {
  radcal::testing::TempFolder folder;
  const std::filesystem::path good = folder.path() / "good.yaml";
  const std::filesystem::path bad = folder.path() / "bad.yaml";
  std::ofstream(good) << "window:\n  length_s: 30\n";
  std::ofstream(bad) << "window:\n  length_s: -1\n  knots: 3\n";

  std::ostringstream out;
  EXPECT_EQ(CheckConfig(good, out), 0);
  EXPECT_EQ(out.str(), good.string() + ": ok\n");

  out.str("");
  EXPECT_EQ(CheckConfig(bad, out), 1);
  EXPECT_EQ(out.str(), bad.string() + ":2: window.length_s: -1 is out of range [1, 3600] s\n" +
                           bad.string() + ":3: window.knots: unknown key\n");

  out.str("");
  EXPECT_EQ(CheckConfig(folder.path() / "absent.yaml", out), 1);
  EXPECT_THAT(out.str(), HasSubstr("absent.yaml: no such file"));
}

// --- the schema and the shipped file ------------------------------------------------------------

struct FileKey {
  int line = 0;            // 1-based
  std::string value_text;  // as written after "key:", without the comment
  std::string comment;     // the comment lines above the key and the one after it
};

std::string Trim(const std::string& text) {
  const auto begin = text.find_first_not_of(" \t");
  if (begin == std::string::npos) return "";
  return text.substr(begin, text.find_last_not_of(" \t") - begin + 1);
}

/// The comment of the key on 1-based `line`: the comment lines right above it and the comment
/// after its value.
std::string CommentOf(const std::vector<std::string>& lines, int line) {
  const std::string& text = lines[static_cast<std::size_t>(line - 1)];
  const std::size_t hash = text.find(" #");
  std::string comment = hash == std::string::npos ? "" : text.substr(hash + 2);
  for (int above = line - 2; above >= 0; --above) {
    const std::string previous = Trim(lines[static_cast<std::size_t>(above)]);
    if (previous.empty() || previous.front() != '#') break;
    comment = previous.substr(1) + " " + comment;
  }
  return comment;
}

/// Every leaf key of the file by its schema path ("radars[]." for the keys of the one radar),
/// with what is written on its line and the comment that documents it.
void CollectKeys(const YAML::Node& map, const std::string& prefix,
                 const std::vector<std::string>& lines, std::map<std::string, FileKey>* keys) {
  for (const auto& entry : map) {
    const YAML::Node& key_node = entry.first;
    const YAML::Node& value = entry.second;
    const std::string path = prefix + key_node.Scalar();
    if (value.IsMap()) {
      CollectKeys(value, path + ".", lines, keys);
      continue;
    }
    if (path == "radars" && value.IsSequence()) {
      ASSERT_EQ(value.size(), 1u) << "the default configuration has one radar";
      const int line = key_node.Mark().line + 1;
      (*keys)[path] = FileKey{line, "", CommentOf(lines, line)};
      CollectKeys(value[0], "radars[].", lines, keys);
      continue;
    }
    FileKey key;
    key.line = key_node.Mark().line + 1;
    const std::string& text = lines[static_cast<std::size_t>(key.line - 1)];
    // A YAML comment starts with " #" outside quotes; the shipped values have no '#'.
    const std::size_t colon = text.find(':', text.find(key_node.Scalar()));
    const std::size_t hash = text.find(" #", colon);
    key.value_text = Trim(
        text.substr(colon + 1, hash == std::string::npos ? std::string::npos : hash - colon - 1));
    key.comment = CommentOf(lines, key.line);
    (*keys)[path] = key;
  }
}

TEST(DaemonConfigSchemaTest, ShippedFileListsEveryKeyWithItsDefaultAndAComment) {
  const std::filesystem::path path = kConfigDir / "radcald.yaml";
  const std::string text = ReadFile(path);
  std::vector<std::string> lines;
  std::istringstream stream(text);
  for (std::string line; std::getline(stream, line);) lines.push_back(line);

  std::map<std::string, FileKey> file_keys;
  CollectKeys(YAML::Load(text), "", lines, &file_keys);

  std::set<std::string> schema_paths;
  for (const ConfigKey& key : DaemonConfigSchema()) {
    schema_paths.insert(key.path);
    const auto found = file_keys.find(key.path);
    if (found == file_keys.end()) {
      ADD_FAILURE() << path << ": missing key " << key.path;
      continue;
    }
    const FileKey& file_key = found->second;
    const std::string where = path.string() + ":" + std::to_string(file_key.line) + ": " + key.path;
    EXPECT_FALSE(Trim(file_key.comment).empty()) << where << ": no comment";
    if (key.type == ConfigType::kRadarList) continue;
    EXPECT_EQ(file_key.value_text, key.default_yaml) << where << ": not the default";
    if (!key.unit.empty()) {
      EXPECT_THAT(file_key.comment, HasSubstr("[" + key.unit + "]")) << where << ": no unit";
    }
    for (const std::string& choice : key.choices) {
      EXPECT_THAT(file_key.comment, HasSubstr(choice)) << where << ": choice not listed";
    }
  }
  for (const auto& [file_path, file_key] : file_keys) {
    EXPECT_TRUE(schema_paths.contains(file_path))
        << path << ":" << file_key.line << ": " << file_path << " is not in the schema";
  }
}

TEST(DaemonConfigSchemaTest, EveryKeyHasADescriptionAndAValidDefault) {
  std::set<std::string> paths;
  for (const ConfigKey& key : DaemonConfigSchema()) {
    EXPECT_TRUE(paths.insert(key.path).second) << "declared twice: " << key.path;
    EXPECT_FALSE(key.description.empty()) << key.path;
    EXPECT_FALSE(key.default_yaml.empty()) << key.path;
    if (key.type == ConfigType::kEnum) {
      EXPECT_THAT(key.choices, ::testing::Contains(key.default_yaml)) << key.path;
    }
    if (key.type == ConfigType::kInt || key.type == ConfigType::kDouble) {
      EXPECT_TRUE(key.min && key.max) << key.path << " has no range";
    }
    EXPECT_EQ(key.required, key.path == "radars[].name" || key.path == "radars[].source");
  }
  EXPECT_TRUE(paths.contains("radars"));
}

TEST(DaemonConfigSchemaTest, EnumNamesRoundTrip) {
  EXPECT_STREQ(ToString(LogLevel::kOff), "off");
  EXPECT_STREQ(ToString(CameraSource::kLcm), "lcm");
  EXPECT_STREQ(ToString(CameraPoseMode::kAprilTag), "apriltag");
  EXPECT_STREQ(ToString(RadarSource::kReplay), "replay");
  EXPECT_STREQ(ToString(SerialFraming::kPeopleCounting), "people-counting");
  EXPECT_STREQ(ToString(CanMode::kClassic), "classic");
  EXPECT_STREQ(ToString(ReplayFormat::kRosbag), "rosbag");
  EXPECT_STREQ(ToString(ReplayPace::kAsFastAsPossible), "as-fast-as-possible");
  EXPECT_STREQ(ToString(EgoVelocityModel::kPlanar), "planar");
  EXPECT_STREQ(ToString(EgoVelocityFit::kOrthogonalDistance), "odr");
  EXPECT_STREQ(ToString(RadarResidual::kEgoVelocity), "ego-velocity");
  EXPECT_STREQ(ToString(DriftPolicy::kHold), "hold");
  // Every name a file may use is read back into the same enumerator.
  for (const char* name : {"trace", "debug", "info", "warn", "error", "critical", "off"}) {
    const DaemonConfig config = Load(std::string("daemon:\n  log_level: ") + name + "\n");
    EXPECT_STREQ(ToString(config.daemon.log_level), name);
  }
}

// --- Describe -------------------------------------------------------------------------------

TEST(DaemonConfigDescribeTest, PrintsEveryKeyAndMarksChangedValues) {
  DaemonConfig config;
  config.window.length = std::chrono::seconds(30);
  config.radars[0].can.sensor_offset = 0x300;
  config.radars.push_back(RadarConfig{});
  config.radars[1].name = "rear";
  const std::string text = Describe(config);
  EXPECT_THAT(text, HasSubstr("\nwindow.length_s = 30  (default: 60)\n"));
  EXPECT_THAT(text, HasSubstr("\nwindow.knot_spacing_s = 0.1\n"));
  EXPECT_THAT(text, HasSubstr("\nradars = 2\n"));
  EXPECT_THAT(text, HasSubstr("\nradars[0].can.sensor_offset = 0x300  (default: 0x000)\n"));
  EXPECT_THAT(text, HasSubstr("\nradars[1].name = rear  (default: radar0)\n"));
  EXPECT_THAT(text, HasSubstr("\nradars[1].initial.quaternion_wxyz = null\n"));
  EXPECT_THAT(text, HasSubstr("daemon.state_dir = /var/lib/radcald\n"));
  // One line per key: the top-level keys once, the radar keys once per radar.
  std::size_t radar_keys = 0;
  std::size_t other_keys = 0;
  for (const ConfigKey& key : DaemonConfigSchema()) {
    (key.path.starts_with("radars[].") ? radar_keys : other_keys) += 1;
  }
  EXPECT_EQ(static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')),
            other_keys + 2 * radar_keys);
}

}  // namespace
}  // namespace radcal::daemon
