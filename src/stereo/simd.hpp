#pragma once
/// Runtime dispatch for the hot loops: GCC function multiversioning (an AVX2 clone and the portable
/// default), off under sanitizers and on other compilers; the scalar default is what tests compare.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && \
    !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
#define ONLINESURG_STEREO_CLONES __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define ONLINESURG_STEREO_CLONES
#endif
