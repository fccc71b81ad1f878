# The core library: one target per module, public headers under lib/include/radcal/<module>/.
# Nothing here depends on drivers, middleware, sockets or threads.
add_subdirectory(src/core)
add_subdirectory(src/geometry)
add_subdirectory(src/spline)
add_subdirectory(src/io)
add_subdirectory(src/sim)
add_subdirectory(src/radar)
add_subdirectory(src/rosbag)
add_subdirectory(src/calib)
add_subdirectory(src/camera)
add_subdirectory(src/render)
add_subdirectory(src/fiducial)
add_subdirectory(src/vo)
