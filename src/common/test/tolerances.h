// Tolerances the tests share, named for what they allow. A test whose bound is its own (a
// figure read from a plot, a physical effect, a sampling error) names it at the top of its file
// with the reason; these are the ones that only allow for floating-point arithmetic, so that a
// check written with them says "exact, but for rounding".
//
//   kRoundOffTol        the same value of order 1..1e3 computed two ways with a handful of
//                       operations: they may differ in the last few bits only
//   kClosedFormTol      a result against its closed form written out in the test, through longer
//                       chains (exp, log, sqrt, trig, sums over many steps): rounding accumulated
//                       over up to a few thousand operations; a wrong law is orders larger
//   kFlowRoundOffTolM3s kRoundOffTol for flows of order 1e-4 m^3/s (1e-11 of the flow)
#pragma once

namespace ehsteer::test {

inline constexpr double kRoundOffTol = 1e-12;
inline constexpr double kClosedFormTol = 1e-9;
inline constexpr double kFlowRoundOffTolM3s = 1e-15;

}  // namespace ehsteer::test
