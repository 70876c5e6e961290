#pragma once
/// Laparoscope sequences the tests render fast (the program and sim tests).
#include "onlinesurg/sim/laparoscope_sequence.hpp"

namespace onlinesurg::testing {

/// `frames` frames of `width`×`height` (the default field of view and lens otherwise) with one ray
/// per pixel, rendered on `threads` threads: small enough for a unit test.
inline sim::LaparoscopeSequenceOptions fast_sequence(int width, int height, int frames,
                                                     int threads) {
  sim::LaparoscopeSequenceOptions o;
  o.width = width;
  o.height = height;
  o.frames = frames;
  o.samples_per_side = 1;
  o.threads = threads;
  return o;
}

}  // namespace onlinesurg::testing
