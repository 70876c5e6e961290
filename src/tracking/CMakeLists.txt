onlinesurg_add_component(NAME tracking
  SOURCES shaft_model.cpp ccd.cpp ground_truth.cpp synthetic.cpp shaft_end.cpp coherence.cpp reinit.cpp tracker.cpp evaluation.cpp kinematics.cpp
  DEPS core io camera robot
  LIBS opencv_core opencv_imgproc opencv_imgcodecs)
