# Peers for bench_tracking_tracker: OpenCV contrib's CSRT and KCF trackers (libopencv-contrib-dev),
# bench-only; the library never links them.
find_package(OpenCV 4 QUIET COMPONENTS tracking)
if(OpenCV_FOUND AND TARGET opencv_tracking AND TARGET bench_tracking_tracker)
  target_link_libraries(bench_tracking_tracker PRIVATE opencv_tracking)
  target_compile_definitions(bench_tracking_tracker PRIVATE ONLINESURG_HAVE_OPENCV_TRACKING=1)
endif()
# The ray-traced sequences come from the simulator (bench only; tracking does not depend on sim).
if(TARGET bench_tracking_rendered)
  target_link_libraries(bench_tracking_rendered PRIVATE onlinesurg::sim)
  if(OpenCV_FOUND AND TARGET opencv_tracking)
    target_link_libraries(bench_tracking_rendered PRIVATE opencv_tracking)
    target_compile_definitions(bench_tracking_rendered PRIVATE ONLINESURG_HAVE_OPENCV_TRACKING=1)
  endif()
endif()
