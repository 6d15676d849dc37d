// Linear action values Q(s, a) = sum_i phi_i(s) * w[i][a] over sparse state features, and the
// greedy action (std-only: the robot-side runtime, deploy/, uses it as the learners do).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "splkeeper/learn/features.hpp"

namespace splkeeper::learn {

namespace detail {

// Largest of q[0..n); four independent running maxima keep the comparisons off one dependency
// chain (and branch-free), which matters for 100+ actions.
inline double max_value(const double* q, int n) {
  double m0 = q[0], m1 = q[0], m2 = q[0], m3 = q[0];
  int a = 1;
  for (; a + 4 <= n; a += 4) {
    m0 = q[a] > m0 ? q[a] : m0;
    m1 = q[a + 1] > m1 ? q[a + 1] : m1;
    m2 = q[a + 2] > m2 ? q[a + 2] : m2;
    m3 = q[a + 3] > m3 ? q[a + 3] : m3;
  }
  for (; a < n; ++a) m0 = q[a] > m0 ? q[a] : m0;
  m0 = m1 > m0 ? m1 : m0;
  m2 = m3 > m2 ? m3 : m2;
  return m2 > m0 ? m2 : m0;
}

// Number of entries of q[0..n) equal to value; *first gets the lowest such index (0 if none).
// Branch-free, scanning downwards so the last match written is the lowest.
inline int count_equal(const double* q, int n, double value, int* first) {
  int count = 0;
  int lowest = 0;
  for (int a = n - 1; a >= 0; --a) {
    const bool equal = q[a] == value;
    count += equal ? 1 : 0;
    lowest = equal ? a : lowest;
  }
  *first = lowest;
  return count;
}

}  // namespace detail

// Q(s, a) = sum_i phi_i(s) * w[i][a] over weights stored feature-major, w[feature][action], that
// someone else owns (a LinearQ, or a policy compiled into a robot's code): the num_actions values
// of one feature are contiguous, so Q(s, .) reads num_active rows of num_actions doubles each.
class LinearQView {
 public:
  // View of num_features x num_actions weights at `weights`; the caller keeps them alive.
  LinearQView(const double* weights, std::uint32_t num_features, int num_actions)
      : weights_(weights), num_features_(num_features), num_actions_(num_actions) {}

  // Q(s, a) for the state with features phi; the same sum, in the same order, as q_values().
  double q_value(const SparseFeatures& phi, int action) const {
    const std::uint32_t n = phi.size();
    if (n == 0) return 0.0;
    const std::uint32_t* index = phi.indices();
    const double* w = weights_ + action;
    const std::size_t stride = static_cast<std::size_t>(num_actions_);
    const auto at = [&](std::uint32_t i) { return w[index[i] * stride]; };
    if (!phi.is_binary()) {
      const double* value = phi.values();
      double q = value[0] * at(0);
      for (std::uint32_t i = 1; i < n; ++i) q += value[i] * at(i);
      return q;
    }
    std::uint32_t i = 0;
    double q;
    if (n >= 4) {
      q = (at(0) + at(1)) + (at(2) + at(3));
      i = 4;
    } else {
      q = at(0);
      i = 1;
    }
    for (; i + 4 <= n; i += 4) q += (at(i) + at(i + 1)) + (at(i + 2) + at(i + 3));
    for (; i < n; ++i) q += at(i);
    return q;
  }

  // Q(s, .) for the state with features phi into out (num_actions() values).
  void q_values(const SparseFeatures& phi, double* out) const {
    const std::size_t num_actions = static_cast<std::size_t>(num_actions_);
    const std::uint32_t n = phi.size();
    if (n == 0) {
      std::fill(out, out + num_actions, 0.0);
      return;
    }
    const std::uint32_t* index = phi.indices();
    const auto row = [&](std::uint32_t i) { return weights_ + index[i] * num_actions; };
    if (!phi.is_binary()) {
      const double* value = phi.values();
      add_scaled_row<false>(row(0), value[0], num_actions, out);
      for (std::uint32_t i = 1; i < n; ++i) {
        add_scaled_row<true>(row(i), value[i], num_actions, out);
      }
      return;
    }
    // Four rows per pass, so out is read and written once per four rows.
    std::uint32_t i = 0;
    if (n >= 4) {
      add_four_rows<false>(row(0), row(1), row(2), row(3), num_actions, out);
      i = 4;
    } else {
      std::copy(row(0), row(0) + num_actions, out);
      i = 1;
    }
    for (; i + 4 <= n; i += 4) {
      add_four_rows<true>(row(i), row(i + 1), row(i + 2), row(i + 3), num_actions, out);
    }
    for (; i < n; ++i) add_scaled_row<true>(row(i), 1.0, num_actions, out);
  }

  // Greedy action for phi: the first maximum of Q(s, .), so ties go to the lowest index.
  int greedy_action(const SparseFeatures& phi) const {
    if (num_actions_ <= kStackActions) {
      double q[kStackActions];
      q_values(phi, q);
      int first = 0;  // 0 if q holds only NaN
      detail::count_equal(q, num_actions_, detail::max_value(q, num_actions_), &first);
      return first;
    }
    int best = 0;
    double best_value = q_value(phi, 0);
    for (int a = 1; a < num_actions_; ++a) {
      const double value = q_value(phi, a);
      if (value > best_value) {
        best_value = value;
        best = a;
      }
    }
    return best;
  }

  std::uint32_t num_features() const { return num_features_; }
  int num_actions() const { return num_actions_; }

 private:
  // Up to this many actions Q(s, .) is gathered on the stack before the arg-max.
  static constexpr int kStackActions = 512;

  // The action loops below are unrolled by four into independent locals: the compiler can then
  // pack them into SIMD registers even at -O2, where it does not vectorise the plain loops.

  // out = (r0 + r1) + (r2 + r3), or out += that with kAccumulate (num_actions entries each).
  template <bool kAccumulate>
  static void add_four_rows(const double* r0, const double* r1, const double* r2,
                            const double* r3, std::size_t num_actions, double* out) {
    write_row<kAccumulate>(num_actions, out,
                           [=](std::size_t a) { return (r0[a] + r1[a]) + (r2[a] + r3[a]); });
  }

  // out = v * r, or out += v * r with kAccumulate (num_actions entries each).
  template <bool kAccumulate>
  static void add_scaled_row(const double* r, double v, std::size_t num_actions, double* out) {
    write_row<kAccumulate>(num_actions, out, [=](std::size_t a) { return v * r[a]; });
  }

  // out[a] = value(a), or out[a] += value(a) with kAccumulate, for a < num_actions.
  template <bool kAccumulate, class Value>
  static void write_row(std::size_t num_actions, double* out, Value value) {
    std::size_t a = 0;
    for (; a + 4 <= num_actions; a += 4) {
      double x0 = value(a);
      double x1 = value(a + 1);
      double x2 = value(a + 2);
      double x3 = value(a + 3);
      if (kAccumulate) {
        x0 = out[a] + x0;
        x1 = out[a + 1] + x1;
        x2 = out[a + 2] + x2;
        x3 = out[a + 3] + x3;
      }
      out[a] = x0;
      out[a + 1] = x1;
      out[a + 2] = x2;
      out[a + 3] = x3;
    }
    for (; a < num_actions; ++a) out[a] = kAccumulate ? out[a] + value(a) : value(a);
  }

  const double* weights_;
  std::uint32_t num_features_;
  int num_actions_;
};

// Linear action values that own their weights (layout and sums as LinearQView's).
class LinearQ {
 public:
  // num_features x num_actions weights, all set to initial_weight (optimistic if > 0).
  LinearQ(std::uint32_t num_features, int num_actions, double initial_weight = 0.0)
      : num_features_(num_features), num_actions_(num_actions) {
    if (num_features < 1) detail::throw_invalid("LinearQ num_features", num_features, ">= 1");
    if (num_actions < 1) detail::throw_invalid("LinearQ num_actions", num_actions, ">= 1");
    // Trace offsets are uint32, so every weight must be addressable by one.
    const std::uint64_t size = std::uint64_t{num_features} * static_cast<std::uint64_t>(num_actions);
    if (size > std::uint64_t{0xFFFFFFFF}) detail::throw_invalid("LinearQ num_features * num_actions", size, "< 2^32");
    if (!std::isfinite(initial_weight)) {
      detail::throw_invalid("LinearQ initial_weight", initial_weight, "finite");
    }
    weights_.assign(static_cast<std::size_t>(size), initial_weight);
  }

  // Q(s, a), Q(s, .) and the greedy action for the state with features phi, as LinearQView's.
  double q_value(const SparseFeatures& phi, int action) const { return view().q_value(phi, action); }
  void q_values(const SparseFeatures& phi, double* out) const { view().q_values(phi, out); }
  int greedy_action(const SparseFeatures& phi) const { return view().greedy_action(phi); }
  LinearQView view() const { return {weights_.data(), num_features_, num_actions_}; }

  // Offset of w[feature][action] in weights().
  std::size_t offset(std::uint32_t feature, int action) const {
    return static_cast<std::size_t>(feature) * static_cast<std::size_t>(num_actions_) +
           static_cast<std::size_t>(action);
  }
  // Weight of (feature, action).
  double& weight(std::uint32_t feature, int action) { return weights_[offset(feature, action)]; }
  double weight(std::uint32_t feature, int action) const {
    return weights_[offset(feature, action)];
  }
  void fill(double value) { std::fill(weights_.begin(), weights_.end(), value); }

  // All weights, (num_features x num_actions) row-major, for saving and loading.
  double* weights() { return weights_.data(); }
  const double* weights() const { return weights_.data(); }
  // Number of weights: num_features * num_actions.
  std::size_t num_weights() const { return weights_.size(); }
  std::uint32_t num_features() const { return num_features_; }
  int num_actions() const { return num_actions_; }

 private:
  std::uint32_t num_features_;
  int num_actions_;
  std::vector<double> weights_;
};

}  // namespace splkeeper::learn
