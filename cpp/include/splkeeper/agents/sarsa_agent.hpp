// SARSA(lambda) learners as native agents (agent.hpp): the observation is encoded by a feature
// coder (tile coding or RBFs over the observation's bounds) and fed to one joint learner, or to
// one learner per action axis (the decentralized agents of UChile's NAO work).
#pragma once

#include <algorithm>
#include <cstdint>
#include <type_traits>
#include <utility>
#include <vector>

#include "splkeeper/learn/features.hpp"
#include "splkeeper/learn/observation_transform.hpp"
#include "splkeeper/learn/sarsa_lambda.hpp"

namespace splkeeper::agents {

// The weights and states of a learning agent (agent.hpp) whose learners
// Derived::for_each_learner(agent, f) hands to f in a fixed order: the weights are the learners'
// concatenated in that order, as the trainer's checkpoints and the bindings save and load them.
template <class Derived>
class LearnerWeights {
 public:
  static constexpr bool kLearns = true;

  std::size_t num_weights() const {
    std::size_t n = 0;
    Derived::for_each_learner(self(), [&](const learn::SarsaLambda& l) { n += l.q().num_weights(); });
    return n;
  }
  void get_weights(double* out) const {
    Derived::for_each_learner(self(), [&](const learn::SarsaLambda& l) {
      out = std::copy_n(l.q().weights(), l.q().num_weights(), out);
    });
  }
  void set_weights(const double* in) {
    Derived::for_each_learner(static_cast<Derived&>(*this), [&](learn::SarsaLambda& l) {
      std::copy_n(in, l.q().num_weights(), l.q().weights());
      in += l.q().num_weights();
    });
  }
  // Every learner's state between episodes, in the weights' order, for checkpoints.
  std::vector<learn::LearnerState> learner_states() const {
    std::vector<learn::LearnerState> out;
    Derived::for_each_learner(self(), [&](const learn::SarsaLambda& l) { out.push_back(l.state()); });
    return out;
  }
  void set_learner_states(const learn::LearnerState* in) {
    Derived::for_each_learner(static_cast<Derived&>(*this), [&](learn::SarsaLambda& l) { l.set_state(*in++); });
  }

 private:
  const Derived& self() const { return static_cast<const Derived&>(*this); }
};

// One SARSA(lambda) learner over all joint actions (action width 1).
class SarsaAgent : public LearnerWeights<SarsaAgent> {
 public:
  SarsaAgent(learn::FeatureCoder coder, learn::ObservationTransform transform, int num_actions,
             const learn::SarsaConfig& config)
      : encoder_(std::move(coder), std::move(transform)),
        learner_(encoder_.coder().num_features(), encoder_.coder().max_active(), num_actions, config) {}

  void seed(std::uint64_t seed, std::uint64_t stream) { learner_.reseed(seed, stream); }

  template <class Task>
  void start(const Task&, const float* obs, std::int32_t* action) {
    action[0] = learner_.start(encoder_.encode(obs));
  }
  template <class Task>
  void step(const Task&, double reward, const float* obs, std::int32_t* action) {
    action[0] = learner_.step(reward, encoder_.encode(obs));
  }
  template <class Task>
  void end(const Task&, double reward, bool terminated, const float* obs) {
    if (terminated) learner_.end(reward);
    else learner_.truncate(reward, encoder_.encode(obs));
  }
  template <class Task>
  void act(const Task&, const float* obs, std::int32_t* action) const {
    action[0] = learner_.act(encoder_.encode(obs));
  }

  template <class Agent, class F>
  static void for_each_learner(Agent& agent, F&& f) { f(agent.learner_); }

 private:
  learn::ObservationEncoder encoder_;
  learn::SarsaLambda learner_;
};

// One SARSA(lambda) learner per action axis over shared features and reward (action width =
// number of axes; the task's int32 levels are the learners' ints).
class DecentralizedSarsaAgent : public LearnerWeights<DecentralizedSarsaAgent> {
 public:
  static_assert(std::is_same_v<std::int32_t, int>, "the learners write int levels into int32 actions");

  DecentralizedSarsaAgent(learn::FeatureCoder coder, learn::ObservationTransform transform,
                          const std::vector<int>& levels_per_axis, const learn::SarsaConfig& config)
      : encoder_(std::move(coder), std::move(transform)),
        learners_(encoder_.coder().num_features(), encoder_.coder().max_active(), levels_per_axis, config) {}

  void seed(std::uint64_t seed, std::uint64_t stream) { learners_.reseed(seed, stream); }

  template <class Task>
  void start(const Task&, const float* obs, std::int32_t* action) {
    learners_.start(encoder_.encode(obs), action);
  }
  template <class Task>
  void step(const Task&, double reward, const float* obs, std::int32_t* action) {
    learners_.step(reward, encoder_.encode(obs), action);
  }
  template <class Task>
  void end(const Task&, double reward, bool terminated, const float* obs) {
    if (terminated) learners_.end(reward);
    else learners_.truncate(reward, encoder_.encode(obs));
  }
  template <class Task>
  void act(const Task&, const float* obs, std::int32_t* action) const {
    learners_.act(encoder_.encode(obs), action);
  }

  // The axes' learners in axis order.
  template <class Agent, class F>
  static void for_each_learner(Agent& agent, F&& f) {
    for (int i = 0; i < agent.learners_.num_axes(); ++i) f(agent.learners_.axis(i));
  }

 private:
  learn::ObservationEncoder encoder_;
  learn::DecentralizedSarsa learners_;
};

}  // namespace splkeeper::agents
