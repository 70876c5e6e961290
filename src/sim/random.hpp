#pragma once
// core/random.hpp uses unsigned __int128, which -Wpedantic rejects; silence it at the include
// (reported to the core owner) until the core header marks it __extension__.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpedantic"
#include "onlinesurg/core/random.hpp"
#pragma GCC diagnostic pop
