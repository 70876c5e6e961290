#pragma once
/// core/random.hpp with -Wpedantic silenced: its Random::index uses `unsigned __int128`, which
/// -Wpedantic rejects under -Werror (reported for a fix in core; remove this wrapper then).
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpedantic"
#endif
#include "onlinesurg/core/random.hpp"
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif
