onlinesurg_add_component(NAME gesture
  SOURCES hmm.cpp
  DEPS core io)
