// The commands of the `radcal` tool. Each runs with the arguments after its name and returns the
// process exit code (see ExitCode).
#pragma once

#include <string_view>
#include <vector>

namespace radcal::cli {

/// Exit codes shared by every command (documented in the README).
enum ExitCode : int {
  kExitOk = 0,
  kExitFailure =
      1,           // the command ran but could not do its job (unreadable input, failed write, ...)
  kExitUsage = 2,  // the command line itself is wrong
  kExitDegenerate = 3,         // calibrate: the motion did not excite every parameter
  kExitCalibrationFailed = 4,  // calibrate: the data could not give an answer
};

using Arguments = std::vector<std::string_view>;

int RunSimulate(const Arguments& args);
int RunDecode(const Arguments& args);
int RunEgoVelocity(const Arguments& args);
int RunRecordCan(const Arguments& args);
int RunCalibrate(const Arguments& args);
int RunCameraPoses(const Arguments& args);
int RunTimeline(const Arguments& args);
int RunStatus(const Arguments& args);
int RunRecalibrate(const Arguments& args);
int RunApprove(const Arguments& args);
int RunReject(const Arguments& args);
int RunRollback(const Arguments& args);
int RunPause(const Arguments& args);
int RunResume(const Arguments& args);

}  // namespace radcal::cli
