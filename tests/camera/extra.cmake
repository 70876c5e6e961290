target_link_libraries(${target} PRIVATE opencv_calib3d)
