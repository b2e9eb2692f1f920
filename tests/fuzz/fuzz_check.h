// What a fuzz target asserts beyond "no crash": a property that must hold for
// every input. A failure aborts, so libFuzzer saves the input as a crash.
#pragma once

#include <cstdio>
#include <cstdlib>

#define LC_FUZZ_CHECK(condition, what)                                              \
    do {                                                                           \
        if (!(condition)) {                                                        \
            std::fprintf(stderr, "fuzz property failed: %s (%s:%d)\n", what, __FILE__, __LINE__); \
            std::abort();                                                          \
        }                                                                          \
    } while (0)
