find_package(embree 3 REQUIRED)
onlinesurg_add_component(NAME sim
  SOURCES decoding_experiment.cpp ground_truth.cpp laparoscope_sequence.cpp mesh_io.cpp mesh_readers.cpp procedural.cpp projector.cpp renderer.cpp rig.cpp scene.cpp scene_file.cpp output.cpp
  DEPS core io camera robot pattern
  LIBS opencv_core
  PRIVATE_LIBS embree opencv_imgproc)
onlinesurg_export_dependency("embree 3")
