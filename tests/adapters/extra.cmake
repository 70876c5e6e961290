# The OpenCV stereo camera (onlinesurg::adapters_opencv) joins this executable when it is built:
# its own test and a harness in the typed safety-contract test (ONLINESURG_TEST_VIDEO).
if(TARGET onlinesurg::adapters_opencv)
  target_sources(${target} PRIVATE ${CMAKE_CURRENT_LIST_DIR}/opencv/video_stereo_camera_test.cpp)
  target_link_libraries(${target} PRIVATE onlinesurg::adapters_opencv)
  target_compile_definitions(${target} PRIVATE ONLINESURG_TEST_VIDEO)
endif()
