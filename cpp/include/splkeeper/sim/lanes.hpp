// What the batch envs' SIMD lanes share: functions forced inline into the lane loops, the loop
// pragma that promises the compiler that lanes do not alias, and the choice at run time of the
// instruction set each lane loop runs on.
//
// A lane loop runs the scalar code of one scene over structure-of-arrays columns; the compiler
// vectorises it. Without FMA contraction or fast-math (see CMakeLists.txt), SIMD additions,
// multiplications, divisions and square roots round exactly as scalar ones do, so lanes give
// the same bits as the scalar code on every instruction set.
#pragma once

// A call left inside a lane loop keeps it from being vectorised, whatever the inliner thinks.
#if defined(__GNUC__)
#define SPLKEEPER_LANE_INLINE inline __attribute__((always_inline))
#define SPLKEEPER_LANE_LAMBDA __attribute__((always_inline))
#else
#define SPLKEEPER_LANE_INLINE inline
#define SPLKEEPER_LANE_LAMBDA
#endif

// Placed before a lane loop: iterations touch disjoint lanes.
#if defined(__clang__)
#define SPLKEEPER_LANE_LOOP _Pragma("clang loop vectorize(assume_safety)")
#elif defined(__GNUC__)
#define SPLKEEPER_LANE_LOOP _Pragma("GCC ivdep")
#else
#define SPLKEEPER_LANE_LOOP
#endif

// x86 builds target the baseline instruction set; lane loops get AVX2 and AVX-512 builds too,
// chosen at run time. The AVX-512 build uses 512-bit vectors, which GCC would otherwise avoid.
#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
#define SPLKEEPER_LANES_X86 1
#define SPLKEEPER_AVX2_TARGET __attribute__((target("avx2")))
#if defined(__clang__)
#define SPLKEEPER_AVX512_TARGET __attribute__((target("avx512f,avx512dq,avx512vl,avx512bw"), min_vector_width(512)))
#else
#define SPLKEEPER_AVX512_TARGET \
  __attribute__((target("avx512f,avx512dq,avx512vl,avx512bw,prefer-vector-width=512")))
#endif
#endif

namespace splkeeper::sim {

// The instruction sets lane loops are built for, from the baseline up.
enum class LaneIsa : int { kBaseline = 0, kAvx2 = 1, kAvx512 = 2 };

inline const char* lane_isa_name(LaneIsa isa) {
  switch (isa) {
    case LaneIsa::kAvx512: return "avx512";
    case LaneIsa::kAvx2: return "avx2";
    case LaneIsa::kBaseline: break;
  }
  return "baseline";
}

// The best of them this CPU runs (the baseline where there are no other builds).
inline LaneIsa best_lane_isa() {
#ifdef SPLKEEPER_LANES_X86
  static const LaneIsa best = [] {
    __builtin_cpu_init();
    if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
        __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512bw"))
      return LaneIsa::kAvx512;
    return __builtin_cpu_supports("avx2") ? LaneIsa::kAvx2 : LaneIsa::kBaseline;
  }();
  return best;
#else
  return LaneIsa::kBaseline;
#endif
}

// The instruction set a lane loop runs on: the best this CPU runs, but none above `limit`
// (tests compare them all).
inline LaneIsa lane_isa(LaneIsa limit) {
  const LaneIsa best = best_lane_isa();
  return static_cast<int>(limit) < static_cast<int>(best) ? limit : best;
}

#ifdef SPLKEEPER_LANES_X86
namespace detail {
template <class Body>
SPLKEEPER_AVX512_TARGET void lane_loop_avx512(const Body& body) {
  body();
}
template <class Body>
SPLKEEPER_AVX2_TARGET void lane_loop_avx2(const Body& body) {
  body();
}
}  // namespace detail
#endif

// Runs `body`, a lambda around a lane loop marked SPLKEEPER_LANE_LAMBDA (so that it is inlined
// into, and vectorised for, each build), on the instruction set lane_isa(limit) chooses.
template <class Body>
void run_lane_loop(LaneIsa limit, const Body& body) {
#ifdef SPLKEEPER_LANES_X86
  switch (lane_isa(limit)) {
    case LaneIsa::kAvx512: detail::lane_loop_avx512(body); return;
    case LaneIsa::kAvx2: detail::lane_loop_avx2(body); return;
    case LaneIsa::kBaseline: break;
  }
#else
  (void)limit;
#endif
  body();
}

}  // namespace splkeeper::sim
