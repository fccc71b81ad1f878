// Fuzz target for the text readers that take user files: the radar detection CSV and TUM poses.
// Whatever they accept must write back and read again to the same values (the writers refuse
// exactly what the readers reject).
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>

#include "radcal/io/radar_csv.hpp"
#include "radcal/io/tum_poses.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  {
    std::istringstream in(text);
    const auto frames = radcal::io::ReadRadarCsv(in, "fuzz.csv");
    if (frames.ok()) {
      const auto formatted = radcal::io::FormatRadarCsv(*frames);
      if (!formatted.ok()) std::abort();
      std::istringstream again(*formatted);
      const auto reread = radcal::io::ReadRadarCsv(again, "fuzz-again.csv");
      if (!reread.ok() || !(*reread == *frames)) std::abort();
    }
  }
  {
    std::istringstream in(text);
    const auto poses = radcal::io::ReadTumPoses(in, "fuzz.tum");
    if (poses.ok()) {
      const auto formatted = radcal::io::FormatTumPoses(*poses);
      if (!formatted.ok()) std::abort();
      std::istringstream again(*formatted);
      const auto reread = radcal::io::ReadTumPoses(again, "fuzz-again.tum");
      if (!reread.ok() || reread->size() != poses->size()) std::abort();
      for (std::size_t i = 0; i < poses->size(); ++i) {
        const radcal::StampedPose& a = (*poses)[i];
        const radcal::StampedPose& b = (*reread)[i];
        if (a.stamp != b.stamp || a.segment != b.segment || a.p_world_body != b.p_world_body ||
            a.q_world_body.coeffs() != b.q_world_body.coeffs() ||
            a.covariance.has_value() != b.covariance.has_value() ||
            (a.covariance && *a.covariance != *b.covariance)) {
          std::abort();
        }
      }
    }
  }
  return 0;
}
