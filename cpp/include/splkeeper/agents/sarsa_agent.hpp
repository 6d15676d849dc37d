// SARSA(lambda) learners as native agents (agent.hpp): the observation is encoded by a feature
// coder (tile coding or RBFs over the observation's bounds) and fed to one joint learner, or to
// one learner per action axis (the decentralized agents of UChile's NAO work).
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "splkeeper/learn/features.hpp"
#include "splkeeper/learn/observation_transform.hpp"
#include "splkeeper/learn/sarsa_lambda.hpp"

namespace splkeeper::agents {

using learn::ObservationEncoder;

// One SARSA(lambda) learner over all joint actions (action width 1).
class SarsaAgent {
 public:
  static constexpr bool kLearns = true;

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

  learn::SarsaLambda& learner() { return learner_; }
  const learn::SarsaLambda& learner() const { return learner_; }
  // All weights of the agent (learners concatenated), for saving and loading.
  std::size_t num_weights() const { return learner_.q().num_weights(); }
  void get_weights(double* out) const {
    const double* w = learner_.weights();
    for (std::size_t i = 0; i < num_weights(); ++i) out[i] = w[i];
  }
  void set_weights(const double* in) {
    double* w = learner_.weights();
    for (std::size_t i = 0; i < num_weights(); ++i) w[i] = in[i];
  }
  // The learner's state between episodes (one learner), for checkpoints.
  std::vector<learn::LearnerState> learner_states() const { return {learner_.state()}; }
  void set_learner_states(const learn::LearnerState* in) { learner_.set_state(in[0]); }

 private:
  ObservationEncoder encoder_;
  learn::SarsaLambda learner_;
};

// One SARSA(lambda) learner per action axis over shared features and reward (action width =
// number of axes).
class DecentralizedSarsaAgent {
 public:
  static constexpr bool kLearns = true;

  DecentralizedSarsaAgent(learn::FeatureCoder coder, learn::ObservationTransform transform,
                          const std::vector<int>& levels_per_axis, const learn::SarsaConfig& config)
      : encoder_(std::move(coder), std::move(transform)),
        learners_(encoder_.coder().num_features(), encoder_.coder().max_active(), levels_per_axis, config),
        levels_(levels_per_axis.size()) {}

  void seed(std::uint64_t seed, std::uint64_t stream) { learners_.reseed(seed, stream); }

  template <class Task>
  void start(const Task&, const float* obs, std::int32_t* action) {
    learners_.start(encoder_.encode(obs), levels_.data());
    copy(action);
  }
  template <class Task>
  void step(const Task&, double reward, const float* obs, std::int32_t* action) {
    learners_.step(reward, encoder_.encode(obs), levels_.data());
    copy(action);
  }
  template <class Task>
  void end(const Task&, double reward, bool terminated, const float* obs) {
    if (terminated) learners_.end(reward);
    else learners_.truncate(reward, encoder_.encode(obs));
  }
  template <class Task>
  void act(const Task&, const float* obs, std::int32_t* action) const {
    learners_.act(encoder_.encode(obs), levels_.data());
    copy(action);
  }

  learn::DecentralizedSarsa& learners() { return learners_; }
  std::size_t num_weights() const {
    std::size_t n = 0;
    for (int i = 0; i < learners_.num_axes(); ++i) n += learners_.axis(i).q().num_weights();
    return n;
  }
  void get_weights(double* out) const {
    for (int i = 0; i < learners_.num_axes(); ++i) {
      const learn::SarsaLambda& axis = learners_.axis(i);
      const double* w = axis.weights();
      for (std::size_t k = 0; k < axis.q().num_weights(); ++k) *out++ = w[k];
    }
  }
  void set_weights(const double* in) {
    for (int i = 0; i < learners_.num_axes(); ++i) {
      learn::SarsaLambda& axis = learners_.axis(i);
      double* w = axis.weights();
      for (std::size_t k = 0; k < axis.q().num_weights(); ++k) w[k] = *in++;
    }
  }
  // Every axis learner's state between episodes, in axis order, for checkpoints.
  std::vector<learn::LearnerState> learner_states() const {
    std::vector<learn::LearnerState> out;
    for (int i = 0; i < learners_.num_axes(); ++i) out.push_back(learners_.axis(i).state());
    return out;
  }
  void set_learner_states(const learn::LearnerState* in) {
    for (int i = 0; i < learners_.num_axes(); ++i) learners_.axis(i).set_state(in[i]);
  }

 private:
  void copy(std::int32_t* action) const {
    for (std::size_t i = 0; i < levels_.size(); ++i) action[i] = levels_[i];
  }

  ObservationEncoder encoder_;
  learn::DecentralizedSarsa learners_;
  mutable std::vector<int> levels_;
};

}  // namespace splkeeper::agents
