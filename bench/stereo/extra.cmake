# Peers measured in the same run: OpenCV StereoSGBM / StereoBM (calib3d).
foreach(unit IN ITEMS stereo middlebury gcp_experiment)
  if(TARGET bench_stereo_${unit})
    target_link_libraries(bench_stereo_${unit} PRIVATE opencv_calib3d)
  endif()
endforeach()
