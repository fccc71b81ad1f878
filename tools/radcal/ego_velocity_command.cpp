// `radcal ego-velocity`: the radar's ego-velocity v_r with its covariance, one row per radar frame,
// from any recorded radar log.
#include <algorithm>
#include <cstdio>
#include <map>
#include <string>

#include "command_line.hpp"
#include "commands.hpp"
#include "radar_log_options.hpp"
#include "radcal/io/atomic_file.hpp"
#include "radcal/io/decimal_time.hpp"
#include "radcal/radar/ego_velocity_estimator.hpp"
#include "radcal/replay/radar_log.hpp"

namespace radcal::cli {
namespace {

constexpr const char* kHeader =
    "timestamp_s,vx,vy,vz,cov_xx,cov_xy,cov_xz,cov_yy,cov_yz,cov_zz,inliers,points,status\n";

// One CSV row; the velocity and covariance fields stay empty for a frame without an estimate.
void AppendRow(const RadarFrame& frame, const radar::EgoVelocityResult& result, std::string* csv) {
  io::AppendDecimalSeconds(*csv, frame.stamp);
  char fields[512];
  if (radar::HasEstimate(result.status)) {
    const Eigen::Vector3d& v = result.v_r_mps;
    const Eigen::Matrix3d& P = result.covariance_v_r;
    std::snprintf(fields, sizeof(fields), ",%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g", v.x(),
                  v.y(), v.z(), P(0, 0), P(0, 1), P(0, 2), P(1, 1), P(1, 2), P(2, 2));
  } else {
    std::snprintf(fields, sizeof(fields), ",,,,,,,,,");
  }
  *csv += fields;
  std::snprintf(fields, sizeof(fields), ",%zu,%zu,%s\n", result.inlier_count, result.point_count,
                radar::ToString(result.status));
  *csv += fields;
}

}  // namespace

int RunEgoVelocity(const Arguments& args) {
  std::vector<OptionSpec> specs = {
      {"--radar", "FILE", "recorded radar log (required)"},
      {"--out", "CSV", "ego-velocity CSV to write (required)"},
      {"--min-snr", "DB", "drop detections below this SNR (default 0: keep all)"},
      {"--doppler-sigma", "MPS", "Doppler noise of one detection (default 0.05)"},
      {"--v-max", "MPS",
       "unambiguous radial velocity of the radar profile: unwrap aliased "
       "Doppler (default 0: off)"},
      {"--model", "MODEL", "auto | spatial | planar (default auto: planar when every z is 0)"},
      {"--fit", "FIT", "ls | odr: least squares or orthogonal distance regression (default ls)"},
  };
  AppendRadarLogOptionSpecs("--format", "--topic", &specs);
  CommandLine command_line(
      "ego-velocity",
      "Estimates the radar's velocity w.r.t. the static world, in the radar frame, with its\n"
      "covariance, for every frame of a recorded radar log (RANSAC + least squares on Doppler).",
      std::move(specs));
  if (const auto exit_code = command_line.ParseOrExit(args)) return *exit_code;

  radar::EgoVelocityOptions estimator_options;
  const auto radar_path = command_line.String("--radar", std::nullopt);
  const auto out = command_line.String("--out", std::nullopt);
  const auto log_options = ParseRadarLogOptions(command_line, "--format", "--topic");
  const auto min_snr = command_line.Double("--min-snr", estimator_options.min_snr_db, -100, 200);
  const auto doppler_sigma =
      command_line.Double("--doppler-sigma", estimator_options.doppler_sigma_mps, 1e-4, 10);
  const auto v_max = command_line.Double("--v-max", 0.0, 0.0, 1000.0);
  const auto model = command_line.String("--model", "auto");
  const auto fit = command_line.String("--fit", "ls");
  if (const Error* error = FirstError(radar_path, out, log_options, min_snr, doppler_sigma, v_max))
    return UsageFailure(*error);
  const std::map<std::string, radar::EgoVelocityModel> models = {
      {"auto", radar::EgoVelocityModel::kAuto},
      {"spatial", radar::EgoVelocityModel::kSpatial},
      {"planar", radar::EgoVelocityModel::kPlanar}};
  const std::map<std::string, radar::EgoVelocityFit> fits = {
      {"ls", radar::EgoVelocityFit::kLeastSquares},
      {"odr", radar::EgoVelocityFit::kOrthogonalDistance}};
  if (!models.contains(*model) || !fits.contains(*fit)) {
    std::fprintf(stderr, "radcal ego-velocity: unknown %s\n",
                 models.contains(*model)
                     ? ("--fit '" + *fit + "' (ls, odr)").c_str()
                     : ("--model '" + *model + "' (auto, spatial, planar)").c_str());
    return kExitUsage;
  }
  estimator_options.min_snr_db = *min_snr;
  estimator_options.doppler_sigma_mps = *doppler_sigma;
  estimator_options.doppler_ambiguity_mps = *v_max;
  estimator_options.model = models.at(*model);
  estimator_options.fit = fits.at(*fit);
  if (std::string why; !estimator_options.IsValid(&why)) {
    std::fprintf(stderr, "radcal ego-velocity: %s\n", why.c_str());
    return kExitUsage;
  }

  radar::EgoVelocityEstimator estimator(estimator_options);
  radar::EgoVelocityResult result;
  std::string csv = kHeader;
  std::map<std::string, std::size_t> status_counts;
  const auto replayed = replay::ReplayRadarLog(*radar_path, *log_options, [&](RadarFrame&& frame) {
    estimator.Estimate(frame, &result);
    ++status_counts[radar::ToString(result.status)];
    AppendRow(frame, result, &csv);
  });
  if (!replayed.ok()) {
    std::fprintf(stderr, "radcal ego-velocity: %s\n", replayed.error().ToString().c_str());
    return kExitFailure;
  }
  if (Status written = io::WriteFileAtomically(*out, csv); !written.ok()) {
    std::fprintf(stderr, "radcal ego-velocity: %s\n", written.error().ToString().c_str());
    return kExitFailure;
  }
  std::printf("radcal ego-velocity: %s, %llu frames\n", replay::ToString(replayed->format),
              static_cast<unsigned long long>(replayed->frames));
  for (const auto& [status, count] : status_counts)
    std::printf("  %-18s %zu\n", status.c_str(), count);
  std::printf("wrote %s\n", out->c_str());
  return kExitOk;
}

}  // namespace radcal::cli
