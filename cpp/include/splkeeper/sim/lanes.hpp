// What the batch envs' SIMD lanes share: functions forced inline into the lane loops, the loop
// pragma that promises the compiler that lanes do not alias, and the choice at run time of the
// instruction set each lane loop runs on.
//
// A lane loop runs the scalar code of one scene over structure-of-arrays columns; the compiler
// vectorises it. Without FMA contraction or fast-math (see CMakeLists.txt), SIMD additions,
// multiplications, divisions and square roots round exactly as scalar ones do, so lanes give
// the same bits as the scalar code on every instruction set.
#pragma once

#include <array>
#include <cstddef>
#include <type_traits>
#include <vector>

// A call left inside a lane loop keeps it from being vectorised, whatever the inliner thinks.
// The scalar scene's sub-step is the opposite case: inlined into the trainer's episode loop, GCC
// compiled that loop to about 15 % more instructions (Position training in the Python module).
#if defined(__GNUC__)
#define SPLKEEPER_LANE_INLINE inline __attribute__((always_inline))
#define SPLKEEPER_LANE_LAMBDA __attribute__((always_inline))
#define SPLKEEPER_OUT_OF_LINE __attribute__((noinline))
#else
#define SPLKEEPER_LANE_INLINE inline
#define SPLKEEPER_LANE_LAMBDA
#define SPLKEEPER_OUT_OF_LINE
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
  static constexpr const char* kNames[] = {"baseline", "avx2", "avx512"};  // by LaneIsa's values
  return kNames[static_cast<int>(isa)];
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

// A lane state is a struct of doubles with a `visit_fields(state, visitor)` that calls
// visitor(name, field) for each field once: that list alone drives the columns below.
template <class State>
constexpr int field_count() {
  State probe{};
  int n = 0;
  visit_fields(probe, [&n](const char*, double&) { ++n; });
  return n;
}

// Structure-of-arrays columns of a lane state, one per field.
template <class State>
class LaneColumns {
 public:
  static constexpr int kFields = field_count<State>();
  // A field in the struct but not in its list would be neither loaded nor stored.
  static_assert(kFields == 0 ? std::is_empty_v<State> : kFields * sizeof(double) == sizeof(State),
                "visit_fields must list every field");

  // Raw column pointers, copied by value into a lane loop, so that the compiler sees plain
  // arrays that neither alias nor move.
  struct Pointers {
    std::array<double*, kFields> column;
  };

  void resize(int n) {
    const std::size_t stride = (static_cast<std::size_t>(n) + 7) / 8 * 8 + 8;  // whole cache lines, and one more
    data_.assign(stride * kFields, 0.0);
    for (int k = 0; k < kFields; ++k) pointers_.column[k] = data_.data() + stride * k;
  }
  // Kept from the last resize: loops take them each step, and a wide state has many columns.
  Pointers pointers() const { return pointers_; }
  // The column of the field `select(state)` returns a reference to.
  template <class Select>
  double* column(Select select) {
    State probe{};
    const double* wanted = &select(probe);
    int k = 0, found = 0;
    visit_fields(probe, [&](const char*, double& field) { found = &field == wanted ? k : found, ++k; });
    return pointers_.column[static_cast<std::size_t>(found)];
  }

  // Lane i as a state, and back: in a loop the state stays in registers and unread fields unloaded.
  // Only the first kUsed fields of the list: a loop that never touches the rest neither loads
  // them (they keep their defaults) nor stores them (their columns stay as they are).
  template <int kUsed = kFields>
  SPLKEEPER_LANE_INLINE static State get(const Pointers& p, int i) {
    State s;
    visit_used<kUsed>(s, [&](std::size_t k, double& field) SPLKEEPER_LANE_LAMBDA { field = p.column[k][i]; });
    return s;
  }
  template <int kUsed = kFields>
  SPLKEEPER_LANE_INLINE static void put(const Pointers& p, int i, State& s) {
    visit_used<kUsed>(s, [&](std::size_t k, double& field) SPLKEEPER_LANE_LAMBDA { p.column[k][i] = field; });
  }
  // Copies a state into lane i, and back (the first kUsed fields, as get and put).
  template <int kUsed = kFields>
  void load(int i, const State& s) {
    put<kUsed>(pointers_, i, const_cast<State&>(s));  // only read: the field list takes non-const states
  }
  template <int kUsed = kFields>
  void store(int i, State& s) const {
    visit_used<kUsed>(s, [&](std::size_t k, double& field) SPLKEEPER_LANE_LAMBDA { field = pointers_.column[k][i]; });
  }
  // Lane i as a state, every field, outside the lane loops.
  State at(int i) const { return get(pointers_, i); }

 private:
  // Calls f(column, field) for each of the first kUsed fields of s.
  template <int kUsed, class F>
  SPLKEEPER_LANE_INLINE static void visit_used(State& s, F&& f) {
    std::size_t k = 0;
    visit_fields(s, [&](const char*, double& field) SPLKEEPER_LANE_LAMBDA {
      if (k < static_cast<std::size_t>(kUsed)) f(k, field);
      ++k;
    });
  }

  std::vector<double> data_;  // the columns, a cache line apart (8 KiB apart, lane i of each would share an L1 set)
  Pointers pointers_{};
};

// The lane state of a task that keeps nothing of its own in the lanes.
struct NoLaneFields {};
template <class V>
constexpr void visit_fields(NoLaneFields&, V&&) {}

}  // namespace splkeeper::sim
