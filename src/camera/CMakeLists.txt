onlinesurg_add_component(NAME camera
  SOURCES calibration_io.cpp distortion.cpp pinhole_camera.cpp stereo_design.cpp stereo_rig.cpp
  DEPS core io)
