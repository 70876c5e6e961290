onlinesurg_add_component(NAME io
  SOURCES csv.cpp file.cpp image.cpp image_header.cpp json.cpp shards.cpp stereo_pairs.cpp storage_tree.cpp yaml.cpp
  DEPS core
  LIBS opencv_core opencv_imgproc opencv_imgcodecs nlohmann_json::nlohmann_json)
