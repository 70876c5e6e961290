#pragma once
// Runtime dispatch for the popcount-heavy loops: the x86-64 baseline has no POPCNT instruction, so
// hot loops are compiled twice (POPCNT and generic) and the loader picks one by CPU (GCC function
// multiversioning). Disabled under sanitizers (TSan crashes in the ifunc resolvers, which run
// before its runtime is up) and on other compilers: the generic path remains.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && \
    !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
#define ONLINESURG_POPCNT_CLONES __attribute__((target_clones("popcnt", "default")))
#else
#define ONLINESURG_POPCNT_CLONES
#endif
