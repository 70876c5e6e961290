# Reference experiments scored against ground truth: sim makes the data, stereo/camera the
# algorithms; neither needs the other, so the orchestration lives one floor above both.
onlinesurg_add_component(NAME experiment
  SOURCES lens_inversion.cpp simulated_pair.cpp
  DEPS core io camera pattern sim stereo)
