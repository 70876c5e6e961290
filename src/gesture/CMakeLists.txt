onlinesurg_add_component(NAME gesture
  SOURCES codebook.cpp features.cpp gaussian_gestures.cpp gaussian_hmm.cpp hmm.cpp jigsaws.cpp jigsaws_kinematic.cpp jigsaws_synthetic.cpp kinematics.cpp network.cpp recognizer.cpp spotting_study.cpp study.cpp synthetic.cpp trajectory.cpp
  DEPS core io)
