onlinesurg_add_component(NAME gesture
  SOURCES codebook.cpp features.cpp gaussian_hmm.cpp hmm.cpp jigsaws.cpp recognizer.cpp study.cpp synthetic.cpp trajectory.cpp
  DEPS core io)
