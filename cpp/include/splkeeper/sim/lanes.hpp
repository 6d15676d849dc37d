// What the batch envs' SIMD lanes share: functions forced inline into the lane loops, the loop
// pragma that promises the compiler that lanes do not alias, and the choice of AVX2 at run time.
//
// A lane loop runs the scalar code of one scene over structure-of-arrays columns; the compiler
// vectorises it. Without FMA contraction or fast-math (see CMakeLists.txt), SIMD additions,
// multiplications, divisions and square roots round exactly as scalar ones do, so lanes give
// the same bits as the scalar code on every instruction set.
#pragma once

// A call left inside a lane loop keeps it from being vectorised, whatever the inliner thinks.
#if defined(__GNUC__)
#define SPLKEEPER_LANE_INLINE inline __attribute__((always_inline))
#else
#define SPLKEEPER_LANE_INLINE inline
#endif

// Placed before a lane loop: iterations touch disjoint lanes.
#if defined(__clang__)
#define SPLKEEPER_LANE_LOOP _Pragma("clang loop vectorize(assume_safety)")
#elif defined(__GNUC__)
#define SPLKEEPER_LANE_LOOP _Pragma("GCC ivdep")
#else
#define SPLKEEPER_LANE_LOOP
#endif

// x86 builds target the baseline instruction set; lane loops get a second AVX2 build that is
// chosen at run time.
#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
#define SPLKEEPER_LANES_AVX2 1
#define SPLKEEPER_AVX2_TARGET __attribute__((target("avx2")))
#endif

namespace splkeeper::sim {

// Whether this CPU runs AVX2 (false where there is no AVX2 build).
inline bool lanes_have_avx2() {
#ifdef SPLKEEPER_LANES_AVX2
  static const bool available = [] {
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2") != 0;
  }();
  return available;
#else
  return false;
#endif
}

}  // namespace splkeeper::sim
