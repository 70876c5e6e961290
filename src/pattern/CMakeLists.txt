onlinesurg_add_component(NAME pattern
  SOURCES bound.cpp checker.cpp codeword.cpp codeword_index.cpp decoder.cpp generator.cpp
          pattern_io.cpp phase_decoding.cpp pseudo_random_array.cpp
  DEPS core io
  LIBS opencv_core opencv_imgproc)
