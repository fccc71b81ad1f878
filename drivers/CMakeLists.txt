# Devices and transports: bytes -> framing -> decoding -> typed events. No estimation here.
add_subdirectory(platform)
add_subdirectory(ti_mmwave)
add_subdirectory(can)
add_subdirectory(serial)
add_subdirectory(replay)
add_subdirectory(camera_capture)
add_subdirectory(lcm_pose)
add_subdirectory(sources)
