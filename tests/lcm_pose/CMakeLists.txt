# LCM pose input tests: the wire format and the validator on their own, the subscriber over the
# in-process memq:// provider, and a real UDP multicast round trip between two processes inside a
# network namespace that the test creates (skipped where namespaces cannot be made).
radcal_lcm_cpp_types(radcal_lcm_test_types ${CMAKE_CURRENT_SOURCE_DIR}/radcal_test/heartbeat_t.lcm)
radcal_add_test(radcal_lcm_pose_test
  SOURCES pose_message_test.cpp pose_validator_test.cpp pose_subscriber_test.cpp
          pose_subscriber_udpm_test.cpp
  LIBS radcal_lcm_pose radcal_lcm_test_types)
target_include_directories(radcal_lcm_pose_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
