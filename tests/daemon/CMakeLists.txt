# radcald's configuration: schema, loader, shipped files.
radcal_add_test(radcald_config_test SOURCES config_test.cpp LIBS radcald_config yaml-cpp)
target_include_directories(radcald_config_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)

# The configuration's defaults held to those of the options they feed: links the libraries only
# for their options structs.
radcal_add_test(radcald_config_defaults_test SOURCES config_defaults_test.cpp
                LIBS radcald_config radcal_calib radcal_radar radcal_serial radcal_can
                     radcal_replay radcal_ti_mmwave radcal_camera_capture radcal_lcm_pose
                     radcal_fiducial radcal_online)

# The source factory: every configured kind opened, unopenable devices named.
radcal_add_test(radcald_source_factory_test SOURCES source_factory_test.cpp
                LIBS radcald_runtime radcal_ti_mmwave opencv_imgcodecs)
target_include_directories(radcald_source_factory_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
