# vinav_live: live sources — Kinect v1 through libfreenect, Xsens MT (MTData2) and line-based CSV IMUs over a serial
# port or stdin, the host clock they are stamped in, and fakenect dumps for testing without a device.
vinav_library(vinav_live sensors/live)
find_package(Threads REQUIRED)
target_link_libraries(vinav_live PUBLIC vinav_sensors ${OpenCV_LIBS} PRIVATE PkgConfig::FREENECT Threads::Threads)
