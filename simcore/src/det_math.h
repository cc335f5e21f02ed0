// Deterministic transcendental functions (docs/model.md section 8): the same
// bits on every IEEE-754 CPU and with every libm. glibc picks an FMA or a
// non-FMA variant of log and pow at run time, and the two disagree in the last
// bit now and then; the random stream and the summary call these instead.
// Built from + - * / only (det_math.cc is compiled with -ffp-contract=off, so
// no compiler fuses a multiply and an add), in double-double arithmetic, and
// rounded once to double: correctly rounded except when the exact value lies
// within about 2^-100 relative of a rounding boundary.
#ifndef SIMCORE_SRC_DET_MATH_H_
#define SIMCORE_SRC_DET_MATH_H_

#include <cstdint>

namespace simcore {

// Natural logarithm, correctly rounded (see above). log(1) = 0, log(+0) =
// -inf, log(x < 0) = NaN, log(+inf) = +inf, log(NaN) = NaN.
double DetLog(double x);

// The same without the fast path: the reference the fast path is tested
// against (slower, ~0.5 us).
double DetLogAccurate(double x);

// base^n for an integer n, correctly rounded (see above) for normal results:
// repeated squaring in double-double, then one rounding.
double DetPowInt(double base, int64_t n);

// How many DetLog calls took the accurate path (a test's counter; not
// thread-safe, approximate under threads).
uint64_t DetLogSlowPathCount();

}  // namespace simcore

#endif  // SIMCORE_SRC_DET_MATH_H_
