onlinesurg_add_component(NAME tracking
  SOURCES shaft_model.cpp ccd.cpp synthetic.cpp
  DEPS core io camera
  LIBS opencv_core opencv_imgproc)
