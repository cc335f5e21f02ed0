// What the harnesses of tests/fuzz/ share: a failed property aborts with its
// text, so libFuzzer saves the input as a crash.
#ifndef PLATOONLAB_TESTS_FUZZ_FUZZ_CHECK_H_
#define PLATOONLAB_TESTS_FUZZ_FUZZ_CHECK_H_

#include <cstdio>
#include <cstdlib>

#define FUZZ_CHECK(cond)                                                       \
  do {                                                                         \
    if (!(cond)) {                                                             \
      std::fprintf(stderr, "%s:%d: property failed: %s\n", __FILE__, __LINE__, \
                   #cond);                                                     \
      std::abort();                                                            \
    }                                                                          \
  } while (0)

#endif  // PLATOONLAB_TESTS_FUZZ_FUZZ_CHECK_H_
