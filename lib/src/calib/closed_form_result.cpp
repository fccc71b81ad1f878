#include "radcal/calib/closed_form_result.hpp"

namespace radcal::calib {

const char* ToString(ClosedFormStatus status) {
  switch (status) {
    case ClosedFormStatus::kOk:
      return "ok";
    case ClosedFormStatus::kTimeOffsetAtEdge:
      return "time_offset_at_edge";
    case ClosedFormStatus::kDegenerate:
      return "degenerate";
  }
  return "unknown";
}

const char* ToString(ClosedFormParameter parameter) {
  switch (parameter) {
    case ClosedFormParameter::kRotation:
      return "rotation";
    case ClosedFormParameter::kTranslation:
      return "translation";
    case ClosedFormParameter::kScale:
      return "scale";
    case ClosedFormParameter::kTimeOffset:
      return "time_offset";
  }
  return "unknown";
}

}  // namespace radcal::calib
