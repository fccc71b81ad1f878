#include "radcal/calib/calibration_result.hpp"

namespace radcal::calib {

const char* ToString(CalibrationStatus status) {
  switch (status) {
    case CalibrationStatus::kOk:
      return "ok";
    case CalibrationStatus::kDegenerate:
      return "degenerate";
    case CalibrationStatus::kFailed:
      return "failed";
  }
  return "failed";
}

}  // namespace radcal::calib
