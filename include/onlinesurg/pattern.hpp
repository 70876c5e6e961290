#pragma once
/// Facade of the pattern component: globally unique Hamming projection patterns (Sec. 3.3.4),
/// codeword indexes (Algorithm 1, brute force, multi-index hashing), the bound (3.45), the
/// independent checker, pattern files, and the decoder (Sec. 3.3.5 "GCPs").
#include "onlinesurg/pattern/bound.hpp"
#include "onlinesurg/pattern/checker.hpp"
#include "onlinesurg/pattern/codeword.hpp"
#include "onlinesurg/pattern/codeword_index.hpp"
#include "onlinesurg/pattern/decoder.hpp"
#include "onlinesurg/pattern/generator.hpp"
#include "onlinesurg/pattern/pattern_io.hpp"
#include "onlinesurg/pattern/phase_decoding.hpp"
#include "onlinesurg/pattern/pseudo_random_array.hpp"
