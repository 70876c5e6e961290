# Hardware adapters (issue 12): device interfaces named after CRTK, simulated and replay devices
# (always built: they need only the library), and optional implementations on third-party
# packages, each its own target. The core never includes them; onlinesurg::onlinesurg does not
# link them (find_package(onlinesurg COMPONENTS adapters) and link onlinesurg::adapters).
onlinesurg_add_component(NAME adapters
  SOURCES safety.cpp simulated_arm.cpp simulated_devices.cpp replay.cpp
  DEPS control sim gesture robot io core)
set(adapters_components adapters)

# onlinesurg::adapters_opencv: a stereo camera on cv::VideoCapture (V4L2, GStreamer, files).
set(ONLINESURG_WITH_VIDEO AUTO CACHE STRING
    "Build onlinesurg::adapters_opencv (cv::VideoCapture): AUTO (when OpenCV videoio is found), ON, OFF")
set_property(CACHE ONLINESURG_WITH_VIDEO PROPERTY STRINGS AUTO ON OFF)
if(NOT ONLINESURG_WITH_VIDEO STREQUAL "OFF")
  if(ONLINESURG_WITH_VIDEO STREQUAL "ON")
    find_package(OpenCV 4 REQUIRED COMPONENTS core videoio)
  else()
    find_package(OpenCV 4 QUIET COMPONENTS core videoio)
  endif()
  if(TARGET opencv_videoio)
    onlinesurg_add_component(NAME adapters_opencv
      SOURCES opencv/video_stereo_camera.cpp
      DEPS adapters
      LIBS opencv_core opencv_videoio)
    onlinesurg_export_dependency("OpenCV 4 COMPONENTS core videoio")
    list(APPEND adapters_components adapters_opencv)
    message(STATUS "onlinesurg: adapters_opencv (cv::VideoCapture) enabled")
  else()
    message(STATUS "onlinesurg: OpenCV videoio not found, adapters_opencv not built")
  endif()
endif()

# Tests (tests/adapters) and the installed config's component list see the adapters.
set(ONLINESURG_ENABLED_COMPONENTS ${ONLINESURG_ENABLED_COMPONENTS} ${adapters_components}
    PARENT_SCOPE)
