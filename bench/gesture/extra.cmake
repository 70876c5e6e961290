# Optional bench-only peer: GHMM (LGPL, Debian libghmm-dev), measured in the same run as ours.
# It is never linked into a library target. Without it the benchmark runs our side only.
find_path(ONLINESURG_GHMM_INCLUDE_DIR ghmm/ghmm.h)
find_library(ONLINESURG_GHMM_LIBRARY ghmm)
if(ONLINESURG_GHMM_INCLUDE_DIR AND ONLINESURG_GHMM_LIBRARY AND TARGET bench_gesture_hmm)
  message(STATUS "gesture bench: GHMM peer found (${ONLINESURG_GHMM_LIBRARY})")
  target_include_directories(bench_gesture_hmm SYSTEM PRIVATE ${ONLINESURG_GHMM_INCLUDE_DIR})
  target_link_libraries(bench_gesture_hmm PRIVATE ${ONLINESURG_GHMM_LIBRARY})
  target_compile_definitions(bench_gesture_hmm PRIVATE ONLINESURG_HAVE_GHMM=1)
else()
  message(STATUS "gesture bench: GHMM (libghmm-dev) not found, peer comparison skipped")
endif()
