find_package(nanoflann REQUIRED)  # header-only k-d tree, used privately by gcp.cpp (BSD)
onlinesurg_add_component(NAME stereo
  SOURCES alpha_expansion.cpp belief_propagation.cpp bp_fast.cpp cost.cpp gcp.cpp matcher.cpp max_flow.cpp
          metrics.cpp mrf.cpp pattern_gcps.cpp pruned_bp.cpp refinement.cpp
  DEPS core io camera pattern
  LIBS opencv_core opencv_imgproc opencv_calib3d
  # Header only and private: needed while building, not by the installed library's users.
  PRIVATE_LIBS $<BUILD_INTERFACE:nanoflann::nanoflann>)
