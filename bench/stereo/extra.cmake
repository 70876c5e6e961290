# Peers measured in the same run: OpenCV StereoSGBM / StereoBM (calib3d).
if(TARGET bench_stereo_stereo)
  target_link_libraries(bench_stereo_stereo PRIVATE opencv_calib3d)
endif()
