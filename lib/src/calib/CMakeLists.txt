# radcal_calib: spatiotemporal radar-camera calibration. One target_sources line per file, so that
# the batch problem adds its sources beside the initialisation without touching these lines.
add_library(radcal_calib STATIC)
target_sources(radcal_calib PRIVATE camera_velocity.cpp)
target_sources(radcal_calib PRIVATE motion_excitation.cpp)
target_sources(radcal_calib PRIVATE closed_form_options.cpp)
target_sources(radcal_calib PRIVATE closed_form_result.cpp)
target_sources(radcal_calib PRIVATE closed_form_calibration.cpp)
target_link_libraries(radcal_calib
  PUBLIC radcal_core radcal_geometry radcal_spline Ceres::ceres
  PRIVATE radcal_compile_options)
# The batch problem from an initial guess: residuals, solve, identifiability, covariance.
target_sources(radcal_calib PRIVATE batch_calibration_options.cpp)
target_sources(radcal_calib PRIVATE batch_calibrator.cpp)
# Its stages (batch_problem.hpp); each residual kind's template instantiations in a file of its own.
target_sources(radcal_calib PRIVATE batch_problem.cpp)
target_sources(radcal_calib PRIVATE batch_camera_residuals.cpp)
target_sources(radcal_calib PRIVATE batch_radar_residuals.cpp)
target_sources(radcal_calib PRIVATE batch_doppler_residual.cpp)
target_sources(radcal_calib PRIVATE batch_statistics.cpp)
target_sources(radcal_calib PRIVATE calibration_result.cpp)
target_sources(radcal_calib PRIVATE identifiability.cpp)
target_link_libraries(radcal_calib PUBLIC radcal_radar)
# The offline pipeline: ego-velocity -> closed form -> batch.
target_sources(radcal_calib PRIVATE calibration_pipeline.cpp)
# Scale segments: the camera poses split by StampedPose::segment.
target_sources(radcal_calib PRIVATE camera_segment.cpp)
# Which detections are a static world point seen again (multipath ghosts are not).
target_sources(radcal_calib PRIVATE static_scene_check.cpp)
# result.json and the extrinsic files (T_cam_radar): one piece of code for the radcal tool and the
# daemon, which write the same objects.
add_library(radcal_calib_json STATIC)
target_sources(radcal_calib_json PRIVATE calibration_json.cpp)
target_link_libraries(radcal_calib_json
  PUBLIC radcal_calib nlohmann_json::nlohmann_json
  PRIVATE radcal_compile_options)
