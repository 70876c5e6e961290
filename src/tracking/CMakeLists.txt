onlinesurg_add_component(NAME tracking
  SOURCES shaft_model.cpp ccd.cpp synthetic.cpp shaft_end.cpp coherence.cpp reinit.cpp tracker.cpp evaluation.cpp
  DEPS core io camera
  LIBS opencv_core opencv_imgproc opencv_imgcodecs)
