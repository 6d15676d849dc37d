// SARSA(lambda) with linear function approximation and sparse eligibility traces.
//
// The update is the one of Sutton & Barto (2018), sec. 12.7 ("Sarsa(lambda) with binary features
// and linear function approximation"), generalised to real-valued features:
//   delta = r + gamma * Q(s', a') - Q(s, a),  w += (alpha / |phi(s)|^2) * delta * z,
//   z <- gamma * lambda * z,
// with z raised at the features of (s, a) before the weight update. Dividing alpha by the squared
// norm of phi(s) makes alpha a step size per unit of active features (alpha / num_tilings for
// tile coding), so the same alpha works for any number of tilings.
//
// Traces are sparse: a list of (weight offset, value) with a dense weight -> list-slot table for
// O(1) lookup. A pair's trace is raised as soon as the pair is chosen (so trace() includes the
// pair awaiting its update), which is equivalent to raising it at the start of the next update.
// The values are stored divided by a shared scale, so the gamma * lambda decay is one
// multiplication per step; traces below trace_threshold are dropped. A step costs
// O(live traces + active features * actions).
//
// DecentralizedSarsa runs one such learner per action axis over the same features and reward,
// as the UChile team does for the omnidirectional walk (one learner each for Vx, Vy, Vtheta).
#pragma once

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "splkeeper/learn/features.hpp"
#include "splkeeper/learn/linear_q.hpp"
#include "splkeeper/learn/settings.hpp"
#include "splkeeper/sim/rng.hpp"

namespace splkeeper::learn {

// What a learner carries from one episode to the next besides its weights (traces and the
// pending pair are cleared at every start): its exploration RNG, epsilon, temperature and the
// episodes learned. Restoring it with the weights continues the learner bit for bit.
struct LearnerState {
  sim::Rng::State rng{};
  double epsilon = 0.0;
  double temperature = 1.0;
  std::uint64_t episodes = 0;
};

// One SARSA(lambda) learner over num_actions discrete actions, driven through the RL-Glue loop
// start -> step ... -> end | truncate. Learning never allocates after construction.
//
// Randomness (exploration and greedy ties) comes only from the learner's own Rng, so a
// (seed, stream) pair and the same inputs give the same actions and weights on every platform.
// While learning, ties between greedy actions are broken uniformly at random (otherwise a fresh
// table would always favour action 0); act() breaks ties by the lowest index instead, so
// evaluation is deterministic.
class SarsaLambda {
 public:
  // Learner over features of num_features entries with at most max_active active at once.
  // Throws std::invalid_argument for a bad config or size.
  SarsaLambda(std::uint32_t num_features, std::uint32_t max_active, int num_actions,
              const SarsaConfig& config = SarsaConfig{}, std::uint64_t seed = 0,
              std::uint64_t stream = 0)
      : config_(config),
        q_(num_features, num_actions, config.initial_weight),
        rng_(seed, stream, sim::RngDomain::kAgent),
        max_active_(max_active) {
    validate(config_);
    if (max_active < 1 || max_active > num_features) {
      detail::throw_invalid("SarsaLambda max_active", max_active, "in [1, num_features]");
    }
    trace_decay_ = config_.gamma * config_.lambda;
    inverse_trace_decay_ = trace_decay_ > 0.0 ? 1.0 / trace_decay_ : 0.0;
    const double num_weights = static_cast<double>(q_.num_weights());
    double cap = config_.max_traces;
    if (config_.max_traces == 0) {
      cap = num_weights;
      if (trace_decay_ < 1.0 && config_.trace_threshold > 0.0) {
        const double life = std::ceil(std::log(config_.trace_threshold) / std::log(trace_decay_)) + 1.0;
        cap = std::min(num_weights, 2.0 * life * max_active);
      }
    } else if (config_.max_traces < max_active || config_.max_traces > num_weights) {
      detail::throw_invalid("SarsaConfig.max_traces", config_.max_traces,
                            "0 (automatic) or in [max_active, num_features * num_actions]");
    }
    max_traces_ = static_cast<std::uint32_t>(std::max<double>(cap, max_active));
    trace_offset_.resize(max_traces_);
    trace_value_.resize(max_traces_);
    trace_slot_.assign(q_.num_weights(), kNoTrace);
    action_values_.resize(static_cast<std::size_t>(num_actions));
    softmax_weights_.resize(static_cast<std::size_t>(num_actions));
    reset_exploration();
  }

  // Begins an episode in the state with features phi: clears the traces, returns a0.
  int start(const SparseFeatures& phi) {
    clear_traces();
    pending_ = false;
    const int action = choose(phi);
    if (learning_) visit(phi, action, chosen_value_);
    return action;
  }

  // Reward r for the last action and the next state's features: TD update towards
  // r + gamma * Q(s', a') (a' from the behaviour policy), returns a'.
  int step(double reward, const SparseFeatures& phi) {
    const int action = choose(phi);
    if (!learning_) return action;
    if (!pending_) {
      // Learning was switched on mid-episode: start afresh from this state.
      clear_traces();
      visit(phi, action, chosen_value_);
      return action;
    }
    const double delta = reward + config_.gamma * chosen_value_ - pending_value_;
    update_weights(pending_step_size_ * delta, /*decay=*/true);
    visit(phi, action, q_.q_value(phi, action));
    return action;
  }

  // Terminal reward for the last action: update towards r alone, then finish the episode.
  void end(double reward) {
    if (learning_ && pending_) {
      update_weights(pending_step_size_ * (reward - pending_value_), /*decay=*/false);
    }
    finish_episode();
  }

  // Time-limit end in the non-terminal state phi: update towards r + gamma * Q(s', a') with a'
  // drawn from the behaviour policy (not taken), then finish the episode like end().
  void truncate(double reward, const SparseFeatures& phi) {
    if (learning_ && pending_) {
      choose(phi);
      const double delta = reward + config_.gamma * chosen_value_ - pending_value_;
      update_weights(pending_step_size_ * delta, /*decay=*/false);
    }
    finish_episode();
  }

  // Greedy action for phi; ties go to the lowest index. Never changes the learner.
  int act(const SparseFeatures& phi) const { return q_.greedy_action(phi); }

  // false freezes the learner: no weight, trace, exploration or episode-count changes; actions
  // still follow the behaviour policy (combine with set_greedy(true) to evaluate).
  void set_learning(bool enabled) {
    learning_ = enabled;
    pending_ = false;
  }
  // true makes the behaviour policy greedy (epsilon and softmax off; ties still random).
  void set_greedy(bool greedy) { greedy_ = greedy; }

  // Current exploration probability (epsilon-greedy).
  double epsilon() const { return epsilon_; }
  // Current softmax temperature, units of Q.
  double temperature() const { return temperature_; }
  // Episodes finished by end() or truncate() while learning.
  std::uint64_t episodes() const { return episodes_; }

  // Re-seeds the exploration generator (e.g. per run: seed, run index).
  void reseed(std::uint64_t seed, std::uint64_t stream) { rng_.seed(seed, stream, sim::RngDomain::kAgent); }
  // Back to the untrained learner: initial weights, start exploration, no episodes or traces.
  void reset() {
    q_.fill(config_.initial_weight);
    clear_traces();
    reset_exploration();
    pending_ = false;
  }
  // Drops every eligibility trace.
  void clear_traces() {
    for (std::uint32_t k = 0; k < num_traces_; ++k) trace_slot_[trace_offset_[k]] = kNoTrace;
    num_traces_ = 0;
    trace_scale_ = 1.0;
    inverse_trace_scale_ = 1.0;
  }

  // Number of live (non-zero) traces.
  std::uint32_t num_traces() const { return num_traces_; }
  // Capacity of the trace list (SarsaConfig.max_traces or the automatic value).
  std::uint32_t max_traces() const { return max_traces_; }
  // Eligibility of (feature, action); 0 when no trace is live.
  double trace(std::uint32_t feature, int action) const {
    const std::int32_t slot = trace_slot_[q_.offset(feature, action)];
    return slot == kNoTrace ? 0.0 : trace_scale_ * trace_value_[static_cast<std::size_t>(slot)];
  }

  // The action-value function (weights, shapes); mutable e.g. to load weights between episodes.
  const LinearQ& q() const { return q_; }
  LinearQ& q() { return q_; }

  // The state between episodes (see LearnerState).
  LearnerState state() const { return {rng_.state(), epsilon_, temperature_, episodes_}; }
  // Continues from a state() taken between episodes (with the same weights restored).
  void set_state(const LearnerState& state) {
    restore_exploration(state.episodes, state.epsilon, state.temperature);
    rng_.set_state(state.rng);
  }

  // Restores the exploration state of a saved learner: episodes learned, epsilon, temperature.
  void restore_exploration(std::uint64_t episodes, double epsilon, double temperature) {
    if (!(epsilon >= 0.0 && epsilon <= 1.0)) detail::throw_invalid("epsilon", epsilon, "in [0, 1]");
    if (!(std::isfinite(temperature) && temperature > 0.0)) detail::throw_invalid("temperature", temperature, "> 0");
    episodes_ = episodes;
    epsilon_ = epsilon;
    temperature_ = temperature;
  }

 private:
  static constexpr std::int32_t kNoTrace = -1;
  // Stored traces are rescaled to the true value when the shared scale gets this small.
  static constexpr double kRescaleBelow = 1e-64;

  void reset_exploration() {
    epsilon_ = config_.epsilon_start;
    temperature_ = config_.temperature_start;
    episodes_ = 0;
  }

  // Behaviour policy at phi; leaves Q(phi, chosen action) in chosen_value_.
  int choose(const SparseFeatures& phi) {
    const int num_actions = q_.num_actions();
    if (!greedy_ && config_.exploration == Exploration::kEpsilonGreedy && epsilon_ > 0.0 &&
        rng_.uniform() < epsilon_) {
      const auto action =
          static_cast<int>(rng_.uniform_int(static_cast<std::uint32_t>(num_actions)));
      chosen_value_ = q_.q_value(phi, action);
      return action;
    }
    double* q = action_values_.data();
    q_.q_values(phi, q);
    if (!greedy_ && config_.exploration == Exploration::kSoftmax) return sample_softmax(q);
    // Greedy with uniformly random ties: count the maxima, then pick one of them.
    const double best = detail::max_value(q, num_actions);
    chosen_value_ = best;
    int first = 0;
    const int ties = detail::count_equal(q, num_actions, best, &first);
    if (ties <= 1) return first;
    int pick = static_cast<int>(rng_.uniform_int(static_cast<std::uint32_t>(ties)));
    for (int a = 0; a < num_actions; ++a) {
      if (q[a] == best && pick-- == 0) return a;
    }
    return first;
  }
  // Samples a from exp((q[a] - max q) / temperature) (shifted by the maximum against overflow).
  int sample_softmax(const double* q) {
    const int num_actions = q_.num_actions();
    const double best = *std::max_element(q, q + num_actions);
    double* weight = softmax_weights_.data();
    double total = 0.0;
    for (int a = 0; a < num_actions; ++a) {
      weight[a] = std::exp((q[a] - best) / temperature_);
      total += weight[a];
    }
    // The first action whose cumulative weight exceeds u; the last if rounding leaves u >= 0.
    double u = rng_.uniform() * total;
    int action = 0;
    while (action < num_actions - 1 && (u -= weight[action]) >= 0.0) ++action;
    chosen_value_ = q[action];
    return action;
  }


  // Makes (phi, action) the pair awaiting the next TD update: raises its traces and keeps its
  // value Q(phi, action) under the current weights and its step size alpha / |phi|^2.
  void visit(const SparseFeatures& phi, int action, double value) {
    assert(phi.size() <= max_active_);
    const std::uint32_t n = phi.size();
    const std::uint32_t* index = phi.indices();
    const double* values = phi.values();
    const std::size_t num_actions = static_cast<std::size_t>(q_.num_actions());
    const auto chosen = static_cast<std::size_t>(action);
    const double to_stored = inverse_trace_scale_;
    const bool accumulating = config_.trace == TraceType::kAccumulating;
    const bool clear_others = config_.clear_other_actions;
    std::int32_t* slots = trace_slot_.data();
    double* stored = trace_value_.data();
    if (!clear_others && num_traces_ + n <= max_traces_) {
      // Common case: room for every raise and nothing to clear. A fresh trace goes to the end of
      // the list, an existing one is overwritten in place.
      std::uint32_t* offsets = trace_offset_.data();
      std::uint32_t count = num_traces_;
      for (std::uint32_t i = 0; i < n; ++i) {
        const std::size_t offset = static_cast<std::size_t>(index[i]) * num_actions + chosen;
        const double raised = values[i] * to_stored;
        const std::int32_t slot = slots[offset];
        const bool fresh = slot == kNoTrace;
        const std::uint32_t target = fresh ? count : static_cast<std::uint32_t>(slot);
        const double old = fresh ? 0.0 : stored[target];
        stored[target] = accumulating ? old + raised : (std::fabs(raised) >= std::fabs(old) ? raised : old);
        offsets[target] = static_cast<std::uint32_t>(offset);
        slots[offset] = static_cast<std::int32_t>(target);
        count += fresh ? 1u : 0u;
      }
      num_traces_ = count;
    } else {
      for (std::uint32_t i = 0; i < n; ++i) {
        const std::size_t row = static_cast<std::size_t>(index[i]) * num_actions;
        if (clear_others) {
          for (std::size_t b = 0; b < num_actions; ++b) {
            if (b != chosen && slots[row + b] != kNoTrace) remove_trace(row + b);
          }
        }
        const std::size_t offset = row + chosen;
        const double raised = values[i] * to_stored;
        const std::int32_t slot = slots[offset];
        if (slot == kNoTrace) {
          insert_trace(static_cast<std::uint32_t>(offset), raised);
        } else if (accumulating) {
          stored[slot] += raised;
        } else if (std::fabs(raised) >= std::fabs(stored[slot])) {
          stored[slot] = raised;
        }
      }
    }
    pending_value_ = value;
    const double norm = phi.squared_norm();
    // No active features: nothing to normalise by (and no trace was raised).
    pending_step_size_ = norm > 0.0 ? config_.alpha / norm : config_.alpha;
    pending_ = true;
  }

  void insert_trace(std::uint32_t offset, double stored) {
    if (num_traces_ == max_traces_) {
      // Full: evict the weakest trace, which contributes least to future updates.
      const auto weaker = [](double a, double b) { return std::fabs(a) < std::fabs(b); };
      const auto weakest = std::min_element(trace_value_.begin(), trace_value_.begin() + num_traces_, weaker);
      remove_trace(trace_offset_[static_cast<std::size_t>(weakest - trace_value_.begin())]);
    }
    trace_offset_[num_traces_] = offset;
    trace_value_[num_traces_] = stored;
    trace_slot_[offset] = static_cast<std::int32_t>(num_traces_);
    ++num_traces_;
  }

  void remove_trace(std::size_t offset) {
    const auto slot = static_cast<std::uint32_t>(trace_slot_[offset]);
    trace_slot_[offset] = kNoTrace;
    --num_traces_;
    if (slot != num_traces_) {
      trace_offset_[slot] = trace_offset_[num_traces_];
      trace_value_[slot] = trace_value_[num_traces_];
      trace_slot_[trace_offset_[slot]] = static_cast<std::int32_t>(slot);
    }
  }

  // w += step * z over the live traces; with decay, z *= gamma * lambda and traces that fall
  // below the threshold are dropped. Traces are stored as z / trace_scale_, so the decay is one
  // multiplication of the scale instead of one per trace.
  void update_weights(double step, bool decay) {
    double* w = q_.weights();
    std::uint32_t* offsets = trace_offset_.data();
    double* stored = trace_value_.data();
    std::uint32_t n = num_traces_;
    const double step_per_stored = step * trace_scale_;
    if (!decay || trace_decay_ == 0.0) {
      for (std::uint32_t k = 0; k < n; ++k) w[offsets[k]] += step_per_stored * stored[k];
      if (decay) clear_traces();  // gamma * lambda == 0: every trace decays to 0
      return;
    }
    trace_scale_ *= trace_decay_;
    inverse_trace_scale_ *= inverse_trace_decay_;
    const double drop_below = config_.trace_threshold * inverse_trace_scale_;  // stored units
    std::int32_t* slots = trace_slot_.data();
    std::uint32_t k = 0;
    while (k < n) {
      const std::uint32_t offset = offsets[k];
      const double z = stored[k];
      w[offset] += step_per_stored * z;
      if (std::fabs(z) >= drop_below) {
        ++k;
        continue;
      }
      // Swap-remove: the last, not yet visited, trace moves into k.
      slots[offset] = kNoTrace;
      --n;
      if (k != n) {
        offsets[k] = offsets[n];
        stored[k] = stored[n];
        slots[offsets[k]] = static_cast<std::int32_t>(k);
      }
    }
    num_traces_ = n;
    if (trace_scale_ < kRescaleBelow) {
      for (std::uint32_t j = 0; j < n; ++j) stored[j] *= trace_scale_;
      trace_scale_ = 1.0;
      inverse_trace_scale_ = 1.0;
    }
  }

  void finish_episode() {
    if (!learning_) return;
    clear_traces();
    pending_ = false;
    ++episodes_;
    epsilon_ = std::max(config_.epsilon_min, epsilon_ * config_.epsilon_decay);
    temperature_ = std::max(config_.temperature_min, temperature_ * config_.temperature_decay);
  }

  SarsaConfig config_;
  LinearQ q_;
  sim::Rng rng_;
  std::uint32_t max_active_;
  std::uint32_t max_traces_ = 0;

  // Sparse traces: parallel (weight offset, value) lists plus a dense weight -> slot table.
  std::vector<std::uint32_t> trace_offset_;
  std::vector<double> trace_value_;
  std::vector<std::int32_t> trace_slot_;  // kNoTrace or the trace's position in the lists
  std::uint32_t num_traces_ = 0;

  double trace_scale_ = 1.0;          // true trace = trace_scale_ * stored trace_value_
  double inverse_trace_scale_ = 1.0;  // 1 / trace_scale_, kept alongside to avoid divisions
  double trace_decay_ = 0.0;          // gamma * lambda
  double inverse_trace_decay_ = 0.0;  // 1 / (gamma * lambda), 0 when gamma * lambda == 0

  // The (s, a) pair awaiting its TD update; its traces are already raised.
  bool pending_ = false;
  double pending_value_ = 0.0;      // Q(s, a) under the current weights
  double pending_step_size_ = 0.0;  // alpha / |phi(s)|^2
  std::vector<double> action_values_;  // Q(s', .) scratch, num_actions
  std::vector<double> softmax_weights_;  // unnormalised Boltzmann weights scratch, num_actions
  double chosen_value_ = 0.0;          // Q(s', a') of the last choose()

  double epsilon_ = 0.0;
  double temperature_ = 1.0;
  std::uint64_t episodes_ = 0;
  bool learning_ = true;
  bool greedy_ = false;
};

// One SarsaLambda per action axis over the same features and the same reward (the decentralised
// approach for omnidirectional walk commands); axis i chooses among levels_per_axis[i] levels.
// Axis i draws from stream stream * num_axes + i, so axes explore independently.
class DecentralizedSarsa {
 public:
  // Learners for each axis; throws std::invalid_argument for a bad config or axis list.
  DecentralizedSarsa(std::uint32_t num_features, std::uint32_t max_active,
                     const std::vector<int>& levels_per_axis,
                     const SarsaConfig& config = SarsaConfig{}, std::uint64_t seed = 0,
                     std::uint64_t stream = 0) {
    if (levels_per_axis.empty()) {
      detail::throw_invalid("DecentralizedSarsa levels_per_axis.size()", 0, ">= 1");
    }
    axes_.reserve(levels_per_axis.size());
    for (std::size_t i = 0; i < levels_per_axis.size(); ++i) {
      if (levels_per_axis[i] < 1) {
        detail::throw_invalid(detail::indexed("DecentralizedSarsa levels_per_axis", i), levels_per_axis[i], ">= 1");
      }
      axes_.emplace_back(num_features, max_active, levels_per_axis[i], config);
    }
    reseed(seed, stream);
  }

  // Begins an episode; writes one level per axis into actions (num_axes() entries).
  void start(const SparseFeatures& phi, int* actions) {
    for (std::size_t i = 0; i < axes_.size(); ++i) actions[i] = axes_[i].start(phi);
  }
  // Shared reward and next state; every axis updates and writes its next level into actions.
  void step(double reward, const SparseFeatures& phi, int* actions) {
    for (std::size_t i = 0; i < axes_.size(); ++i) actions[i] = axes_[i].step(reward, phi);
  }
  // Terminal reward for every axis.
  void end(double reward) {
    for (auto& axis : axes_) axis.end(reward);
  }
  // Time-limit end for every axis, bootstrapping from phi.
  void truncate(double reward, const SparseFeatures& phi) {
    for (auto& axis : axes_) axis.truncate(reward, phi);
  }
  // Greedy level per axis (lowest index on ties) into actions (num_axes() entries).
  void act(const SparseFeatures& phi, int* actions) const {
    for (std::size_t i = 0; i < axes_.size(); ++i) actions[i] = axes_[i].act(phi);
  }

  int num_axes() const { return static_cast<int>(axes_.size()); }
  // The learner of axis i.
  SarsaLambda& axis(int i) { return axes_[static_cast<std::size_t>(i)]; }
  const SarsaLambda& axis(int i) const { return axes_[static_cast<std::size_t>(i)]; }

  // Learning on or off for every axis (see SarsaLambda::set_learning).
  void set_learning(bool enabled) {
    for (auto& axis : axes_) axis.set_learning(enabled);
  }
  // Greedy behaviour on or off for every axis.
  void set_greedy(bool greedy) {
    for (auto& axis : axes_) axis.set_greedy(greedy);
  }
  // Re-seeds every axis from (seed, stream * num_axes + i).
  void reseed(std::uint64_t seed, std::uint64_t stream) {
    for (std::size_t i = 0; i < axes_.size(); ++i) axes_[i].reseed(seed, stream * axes_.size() + i);
  }
  // Episodes finished while learning (the same on every axis).
  std::uint64_t episodes() const { return axes_.front().episodes(); }

 private:
  std::vector<SarsaLambda> axes_;
};

}  // namespace splkeeper::learn
