find_package(Ceres 2 REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc calib3d ximgproc)
onlinesurg_add_component(NAME control
  SOURCES servo.cpp servo_simulation.cpp path.cpp haptics.cpp cut_simulation.cpp handeye.cpp gaze.cpp gaze_simulation.cpp cut_path_image.cpp structure_extraction.cpp
  DEPS camera robot io core
  LIBS opencv_core opencv_imgproc opencv_calib3d
  PRIVATE_LIBS Ceres::ceres opencv_ximgproc)
onlinesurg_export_dependency("Ceres 2")
