// SARSA(lambda): traces against hand-computed episodes, trace bookkeeping, exploration,
// determinism, learning on small MDPs, decentralised axes, config validation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "splkeeper/learn/features.hpp"
#include "splkeeper/learn/linear_q.hpp"
#include "splkeeper/learn/sarsa_lambda.hpp"
#include "splkeeper/sim/rng.hpp"

namespace {

using splkeeper::learn::DecentralizedSarsa;
using splkeeper::learn::Exploration;
using splkeeper::learn::LinearQ;
using splkeeper::learn::SarsaConfig;
using splkeeper::learn::SarsaLambda;
using splkeeper::learn::SparseFeatures;
using splkeeper::learn::TileCoder;
using splkeeper::learn::TileCoderConfig;
using splkeeper::learn::TraceType;

// Features of a hand-built state: the given indices, all with value 1.
SparseFeatures one_hot(std::vector<std::uint32_t> indices, std::uint32_t capacity = 4) {
  SparseFeatures phi(capacity);
  for (std::uint32_t i : indices) phi.push_back(i, 1.0);
  return phi;
}

// 1-D line [0, 4) cut into unit tiles, one tiling: x in [k, k + 1) activates feature k.
TileCoder unit_tiles() {
  TileCoderConfig config;
  config.low = {0.0};
  config.high = {4.0};
  config.tiles_per_dim = {4};
  config.num_tilings = 1;
  return TileCoder(config);
}

SarsaConfig hand_config(TraceType trace) {
  SarsaConfig config;
  config.alpha = 0.5;
  config.gamma = 0.9;
  config.lambda = 0.8;
  config.trace = trace;
  config.epsilon_start = 0.0;
  config.trace_threshold = 1e-9;
  return config;
}

// Runs the 3-transition episode x = 0.5 -> 1.5 -> 0.5 -> terminal with rewards 1, 0, 2, always
// taking action 0 (action 1 is pinned far below), and returns the agent.
SarsaLambda run_hand_episode(TraceType trace) {
  const TileCoder coder = unit_tiles();
  SarsaLambda agent(coder.num_features(), coder.max_active(), 2, hand_config(trace));
  for (std::uint32_t f = 0; f < coder.num_features(); ++f) agent.q().weight(f, 1) = -100.0;
  SparseFeatures phi(1);
  const double x0 = 0.5, x1 = 1.5, x2 = 0.5;
  coder.encode(&x0, phi);
  EXPECT_EQ(agent.start(phi), 0);
  coder.encode(&x1, phi);
  EXPECT_EQ(agent.step(1.0, phi), 0);
  // delta = 1 + 0.9 * w1 - w0 = 1; w0 = 0.5 * 1 * z0(=1) = 0.5; z0 decays to 0.72.
  EXPECT_NEAR(agent.q().weight(0, 0), 0.5, 1e-12);
  EXPECT_NEAR(agent.trace(0, 0), 0.72, 1e-12);
  coder.encode(&x2, phi);
  EXPECT_EQ(agent.step(0.0, phi), 0);
  // delta = 0 + 0.9 * 0.5 - 0 = 0.45; w0 += 0.5 * 0.45 * 0.72 -> 0.662; w1 = 0.5 * 0.45 -> 0.225;
  // traces decay to z0 = 0.5184, z1 = 0.72, then the revisit of feature 0 raises z0 again.
  EXPECT_NEAR(agent.q().weight(0, 0), 0.662, 1e-12);
  EXPECT_NEAR(agent.q().weight(1, 0), 0.225, 1e-12);
  EXPECT_NEAR(agent.trace(0, 0), trace == TraceType::kReplacing ? 1.0 : 1.5184, 1e-12);
  EXPECT_NEAR(agent.trace(1, 0), 0.72, 1e-12);
  agent.end(2.0);  // delta = 2 - 0.662 = 1.338, no bootstrap
  return agent;
}

TEST(SarsaLambdaTest, ReplacingTracesMatchHandComputedEpisode) {
  const SarsaLambda agent = run_hand_episode(TraceType::kReplacing);
  // Revisit resets z0 to 1: w0 = 0.662 + 0.5 * 1.338 * 1, w1 = 0.225 + 0.5 * 1.338 * 0.72.
  EXPECT_NEAR(agent.q().weight(0, 0), 1.331, 1e-12);
  EXPECT_NEAR(agent.q().weight(1, 0), 0.70668, 1e-12);
  EXPECT_EQ(agent.q().weight(0, 1), -100.0);
  EXPECT_EQ(agent.num_traces(), 0u);
  EXPECT_EQ(agent.episodes(), 1u);
}

TEST(SarsaLambdaTest, AccumulatingTracesMatchHandComputedEpisode) {
  const SarsaLambda agent = run_hand_episode(TraceType::kAccumulating);
  // Revisit adds to z0: 0.5184 + 1 = 1.5184; w0 = 0.662 + 0.5 * 1.338 * 1.5184.
  EXPECT_NEAR(agent.q().weight(0, 0), 1.6778096, 1e-12);
  EXPECT_NEAR(agent.q().weight(1, 0), 0.70668, 1e-12);
}

// Textbook SARSA(lambda) with a dense trace vector over every weight, decayed and thresholded
// eagerly each step; the learner's actions are replayed into it.
class DenseReference {
 public:
  DenseReference(std::uint32_t num_features, int num_actions, const SarsaConfig& config)
      : config_(config), num_actions_(num_actions),
        w_(static_cast<std::size_t>(num_features) * num_actions, config.initial_weight),
        z_(w_.size(), 0.0) {}

  void start(const SparseFeatures& phi, int action) {
    std::fill(z_.begin(), z_.end(), 0.0);
    visit(phi, action);
  }
  void step(double reward, const SparseFeatures& phi, int action) {
    const double delta = reward + config_.gamma * q(phi, action) - q(features_, action_);
    update(delta, true);
    visit(phi, action);
  }
  void end(double reward) { update(reward - q(features_, action_), false); }
  const std::vector<double>& weights() const { return w_; }

 private:
  double q(const SparseFeatures& phi, int action) const {
    double sum = 0.0;
    for (std::uint32_t i = 0; i < phi.size(); ++i) {
      sum += phi.values()[i] * w_[phi.indices()[i] * num_actions_ + action];
    }
    return sum;
  }
  void visit(const SparseFeatures& phi, int action) {
    for (std::uint32_t i = 0; i < phi.size(); ++i) {
      const std::size_t row = static_cast<std::size_t>(phi.indices()[i]) * num_actions_;
      if (config_.clear_other_actions) {
        for (int b = 0; b < num_actions_; ++b) {
          if (b != action) z_[row + b] = 0.0;
        }
      }
      double& z = z_[row + action];
      if (config_.trace == TraceType::kAccumulating) {
        z += phi.values()[i];
      } else if (std::fabs(phi.values()[i]) >= std::fabs(z)) {
        z = phi.values()[i];
      }
    }
    features_ = SparseFeatures(phi.capacity());
    for (std::uint32_t i = 0; i < phi.size(); ++i) features_.push_back(phi.indices()[i], phi.values()[i]);
    action_ = action;
  }
  void update(double delta, bool decay) {
    const double step = config_.alpha / features_.squared_norm() * delta;
    for (std::size_t k = 0; k < w_.size(); ++k) {
      w_[k] += step * z_[k];
      if (decay) {
        z_[k] *= config_.gamma * config_.lambda;
        if (std::fabs(z_[k]) < config_.trace_threshold) z_[k] = 0.0;
      }
    }
  }

  SarsaConfig config_;
  int num_actions_;
  std::vector<double> w_, z_;
  SparseFeatures features_;
  int action_ = 0;
};

TEST(SarsaLambdaTest, SparseTracesMatchADenseTextbookImplementation) {
  TileCoderConfig tiles;
  tiles.low = {0.0, 0.0};
  tiles.high = {1.0, 1.0};
  tiles.tiles_per_dim = {3, 3};
  tiles.num_tilings = 4;
  splkeeper::learn::RbfConfig rbf;
  rbf.low = {0.0, 0.0};
  rbf.high = {1.0, 1.0};
  rbf.centres_per_dim = {4, 4};
  rbf.cutoff_sigmas = 1.5;
  rbf.normalize = true;
  const std::vector<splkeeper::learn::FeatureCoder> coders = {TileCoder(tiles),
                                                              splkeeper::learn::RbfFeatures(rbf)};
  for (const auto& coder : coders) {
    for (int variant = 0; variant < 3; ++variant) {
      SarsaConfig config;
      config.alpha = 0.3;
      config.gamma = 0.9;
      config.lambda = 0.8;
      config.epsilon_start = 0.3;
      config.epsilon_decay = 1.0;
      config.trace_threshold = 1e-3;
      config.initial_weight = 0.1;
      if (variant == 1) config.trace = TraceType::kAccumulating;
      if (variant == 2) config.clear_other_actions = true;
      SarsaLambda agent(coder.num_features(), coder.max_active(), 3, config, 31, variant);
      DenseReference reference(coder.num_features(), 3, config);
      SparseFeatures phi = coder.make_features();
      splkeeper::sim::Rng rng(5, variant);
      auto observe = [&](double x, double y) -> const SparseFeatures& {
        const double s[2] = {x, y};
        coder.encode(s, phi);
        return phi;
      };
      for (int episode = 0; episode < 30; ++episode) {
        double x = rng.uniform(), y = rng.uniform();
        int action = agent.start(observe(x, y));
        reference.start(phi, action);
        for (int t = 0; t < 40; ++t) {
          // Small moves revisit features, which is where trace types differ.
          x = std::min(1.0, std::max(0.0, x + 0.08 * (action - 1) + rng.uniform(-0.03, 0.03)));
          y = std::min(1.0, std::max(0.0, y + rng.uniform(-0.05, 0.05)));
          const double reward = x - 0.5;
          action = agent.step(reward, observe(x, y));
          reference.step(reward, phi, action);
        }
        agent.end(1.0);
        reference.end(1.0);
        for (std::size_t k = 0; k < agent.q().num_weights(); ++k) {
          ASSERT_NEAR(agent.q().weights()[k], reference.weights()[k], 1e-9)
              << "variant " << variant << " episode " << episode << " weight " << k;
        }
      }
    }
  }
}

TEST(LinearQTest, AllActionsAtOnceEqualOneActionAtATime) {
  splkeeper::sim::Rng rng(3, 0);
  for (int num_actions : {1, 2, 3, 4, 5, 8, 13, 125}) {
    LinearQ q(50, num_actions);
    for (std::size_t k = 0; k < q.num_weights(); ++k) q.weights()[k] = rng.uniform(-1.0, 1.0);
    for (std::uint32_t n = 0; n <= 17; ++n) {
      for (bool binary : {true, false}) {
        SparseFeatures phi(17);
        for (std::uint32_t i = 0; i < n; ++i) {
          phi.push_back(rng.uniform_int(50), binary ? 1.0 : rng.uniform(0.0, 2.0));
        }
        std::vector<double> all(static_cast<std::size_t>(num_actions));
        q.q_values(phi, all.data());
        for (int a = 0; a < num_actions; ++a) {
          EXPECT_EQ(all[static_cast<std::size_t>(a)], q.q_value(phi, a));  // bitwise
          double plain = 0.0;
          for (std::uint32_t i = 0; i < n; ++i) plain += phi.values()[i] * q.weight(phi.indices()[i], a);
          EXPECT_NEAR(all[static_cast<std::size_t>(a)], plain, 1e-12);
        }
      }
    }
  }
}

TEST(SarsaLambdaTest, TruncationBootstrapsWhereTerminationDoesNot) {
  SarsaConfig config = hand_config(TraceType::kReplacing);
  for (bool truncated : {false, true}) {
    SarsaLambda agent(4, 1, 1, config);
    agent.q().weight(1, 0) = 2.0;
    agent.start(one_hot({0}));
    if (truncated) {
      agent.truncate(1.0, one_hot({1}));
    } else {
      agent.end(1.0);
    }
    // delta = 1 + 0.9 * 2 = 2.8 when truncated, 1 when terminal; w0 = 0.5 * delta.
    EXPECT_NEAR(agent.q().weight(0, 0), truncated ? 1.4 : 0.5, 1e-12);
    EXPECT_EQ(agent.episodes(), 1u);
    EXPECT_EQ(agent.num_traces(), 0u);
  }
}

TEST(SarsaLambdaTest, AlphaIsAStepSizePerUnitOfActiveFeatures) {
  // With 4 active features each weight moves by alpha / 4 * delta, so Q(s, a) moves by
  // alpha * delta whatever the number of tilings.
  SarsaConfig config = hand_config(TraceType::kReplacing);
  config.alpha = 0.3;
  SarsaLambda agent(8, 4, 1, config);
  const SparseFeatures s = one_hot({0, 2, 5, 7});
  agent.start(s);
  agent.end(10.0);
  EXPECT_NEAR(agent.q().q_value(s, 0), 0.3 * 10.0, 1e-12);
  EXPECT_NEAR(agent.q().weight(5, 0), 0.3 * 10.0 / 4.0, 1e-12);
}

TEST(SarsaLambdaTest, TracesDecayByGammaLambdaAndDropBelowThreshold) {
  SarsaConfig config = hand_config(TraceType::kReplacing);
  config.gamma = 1.0;
  config.lambda = 0.5;
  config.trace_threshold = 0.2;
  SarsaLambda agent(8, 1, 1, config);
  // The current pair's trace is raised when it is visited.
  agent.start(one_hot({0}));
  EXPECT_DOUBLE_EQ(agent.trace(0, 0), 1.0);
  agent.step(0.0, one_hot({1}));
  EXPECT_DOUBLE_EQ(agent.trace(0, 0), 0.5);
  EXPECT_DOUBLE_EQ(agent.trace(1, 0), 1.0);
  EXPECT_EQ(agent.num_traces(), 2u);
  agent.step(0.0, one_hot({2}));
  EXPECT_DOUBLE_EQ(agent.trace(0, 0), 0.25);
  EXPECT_DOUBLE_EQ(agent.trace(1, 0), 0.5);
  EXPECT_EQ(agent.num_traces(), 3u);
  agent.step(0.0, one_hot({3}));
  EXPECT_EQ(agent.trace(0, 0), 0.0);  // 0.125 < 0.2: dropped
  EXPECT_DOUBLE_EQ(agent.trace(1, 0), 0.25);
  EXPECT_DOUBLE_EQ(agent.trace(2, 0), 0.5);
  EXPECT_DOUBLE_EQ(agent.trace(3, 0), 1.0);
  EXPECT_EQ(agent.num_traces(), 3u);
  agent.start(one_hot({5}));  // a new episode keeps only its first pair's trace
  EXPECT_EQ(agent.num_traces(), 1u);
  EXPECT_EQ(agent.trace(1, 0), 0.0);
  EXPECT_EQ(agent.trace(5, 0), 1.0);
}

TEST(SarsaLambdaTest, ReplacingTracesCanClearTheOtherActionsOfVisitedFeatures) {
  for (bool clear : {false, true}) {
    SarsaConfig config = hand_config(TraceType::kReplacing);
    config.clear_other_actions = clear;
    SarsaLambda agent(4, 2, 2, config);
    // State A = {0} prefers action 1; state B = {0, 1} prefers action 0.
    agent.q().weight(0, 1) = 1.0;
    agent.q().weight(1, 0) = 5.0;
    ASSERT_EQ(agent.start(one_hot({0})), 1);
    EXPECT_EQ(agent.trace(0, 1), 1.0);
    ASSERT_EQ(agent.step(0.0, one_hot({0, 1})), 0);  // visits feature 0 with action 0
    if (clear) {
      EXPECT_EQ(agent.trace(0, 1), 0.0);
    } else {
      EXPECT_GT(agent.trace(0, 1), 0.0);
    }
    EXPECT_GT(agent.trace(0, 0), 0.0);
  }
}

TEST(SarsaLambdaTest, FullTraceListEvictsTheWeakestTrace) {
  SarsaConfig config = hand_config(TraceType::kReplacing);
  config.max_traces = 2;
  SarsaLambda agent(8, 1, 1, config);
  EXPECT_EQ(agent.max_traces(), 2u);
  agent.start(one_hot({0}));
  agent.step(0.0, one_hot({1}));
  agent.step(0.0, one_hot({2}));  // raises feature 2 while 0 and 1 are live: 0 is the weakest
  EXPECT_EQ(agent.num_traces(), 2u);
  EXPECT_EQ(agent.trace(0, 0), 0.0);
  EXPECT_NEAR(agent.trace(1, 0), 0.72, 1e-12);
  EXPECT_NEAR(agent.trace(2, 0), 1.0, 1e-12);
}

TEST(SarsaLambdaTest, AutomaticTraceCapCoversTheTraceLifetime) {
  SarsaConfig config;
  config.gamma = 0.9;
  config.lambda = 0.5;
  config.trace_threshold = 1e-3;
  // A unit trace stays above 1e-3 for ceil(log(1e-3) / log(0.45)) = 9 steps.
  const SarsaLambda agent(1000, 8, 3, config);
  EXPECT_EQ(agent.max_traces(), 2u * 10u * 8u);
}

// Corridor of `length` cells: start at 0, action 1 steps right, action 0 left (wall at 0);
// reaching the last cell ends the episode; every step costs -1, so always-right is optimal.
class Corridor {
 public:
  explicit Corridor(int length) : length_(length) {
    TileCoderConfig config;
    config.low = {0.0};
    config.high = {static_cast<double>(length)};
    config.tiles_per_dim = {length};
    config.num_tilings = 4;
    coder_ = std::make_unique<TileCoder>(config);
    phi_.reserve(coder_->max_active());
  }
  const TileCoder& coder() const { return *coder_; }
  const SparseFeatures& features(int cell) {
    const double x = cell + 0.5;
    coder_->encode(&x, phi_);
    return phi_;
  }
  int length() const { return length_; }

  // One learning episode capped at max_steps; returns its length, appends actions to log.
  int run_episode(SarsaLambda& agent, int max_steps, std::vector<int>* log = nullptr) {
    int cell = 0;
    int action = agent.start(features(cell));
    for (int t = 1;; ++t) {
      if (log) log->push_back(action);
      cell = action == 1 ? cell + 1 : std::max(0, cell - 1);
      if (cell == length_ - 1) {
        agent.end(-1.0);
        return t;
      }
      if (t == max_steps) {
        agent.truncate(-1.0, features(cell));
        return t;
      }
      action = agent.step(-1.0, features(cell));
    }
  }

 private:
  int length_;
  std::unique_ptr<TileCoder> coder_;
  SparseFeatures phi_;
};

SarsaConfig corridor_config() {
  SarsaConfig config;
  config.alpha = 0.5;
  config.gamma = 0.95;
  config.lambda = 0.9;
  config.epsilon_start = 0.3;
  config.epsilon_decay = 0.97;
  return config;
}

TEST(SarsaLambdaTest, SameSeedGivesIdenticalRunsDifferentSeedsDiffer) {
  auto run = [](std::uint64_t seed, std::vector<int>* actions) {
    Corridor corridor(8);
    SarsaLambda agent(corridor.coder().num_features(), corridor.coder().max_active(), 2,
                      corridor_config(), seed, 3);
    for (int episode = 0; episode < 30; ++episode) corridor.run_episode(agent, 100, actions);
    return std::vector<double>(agent.q().weights(), agent.q().weights() + agent.q().num_weights());
  };
  std::vector<int> actions_a, actions_b, actions_c;
  const std::vector<double> weights_a = run(42, &actions_a);
  const std::vector<double> weights_b = run(42, &actions_b);
  const std::vector<double> weights_c = run(43, &actions_c);
  EXPECT_EQ(actions_a, actions_b);
  EXPECT_EQ(weights_a, weights_b);  // bitwise
  EXPECT_NE(actions_a, actions_c);
  EXPECT_NE(weights_a, weights_c);

  // reseed() restarts the same stream.
  Corridor corridor(8);
  SarsaLambda agent(corridor.coder().num_features(), corridor.coder().max_active(), 2,
                    corridor_config(), 1, 1);
  std::vector<int> first, second;
  agent.set_learning(false);
  corridor.run_episode(agent, 50, &first);
  agent.reseed(1, 1);
  corridor.run_episode(agent, 50, &second);
  EXPECT_EQ(first, second);
}

class SarsaLambdaLearnsCorridor : public ::testing::TestWithParam<int> {};

TEST_P(SarsaLambdaLearnsCorridor, GreedyPolicyWalksStraightToTheGoal) {
  SarsaConfig config = corridor_config();
  if (GetParam() == 1) config.trace = TraceType::kAccumulating;
  if (GetParam() == 2) {
    config.exploration = Exploration::kSoftmax;
    config.temperature_start = 1.0;
    config.temperature_decay = 0.95;
  }
  if (GetParam() == 3) config.clear_other_actions = true;
  Corridor corridor(10);
  SarsaLambda agent(corridor.coder().num_features(), corridor.coder().max_active(), 2, config,
                    2024, 0);
  for (int episode = 0; episode < 150; ++episode) corridor.run_episode(agent, 200);
  for (int cell = 0; cell < corridor.length() - 1; ++cell) {
    EXPECT_EQ(agent.act(corridor.features(cell)), 1) << "cell " << cell;
  }
  // Greedy, frozen evaluation needs exactly length - 1 steps.
  agent.set_learning(false);
  agent.set_greedy(true);
  EXPECT_EQ(corridor.run_episode(agent, 200), corridor.length() - 1);
  // Q of the start cell approaches the return of the optimal path, -(1 - 0.95^9) / 0.05.
  double q[2];
  agent.q().q_values(corridor.features(0), q);
  EXPECT_NEAR(q[1], -(1.0 - std::pow(0.95, 9)) / 0.05, 0.5);
}

INSTANTIATE_TEST_SUITE_P(TraceAndExplorationVariants, SarsaLambdaLearnsCorridor,
                         ::testing::Values(0, 1, 2, 3));

TEST(SarsaLambdaTest, ExplorationDecaysPerFinishedEpisodeDownToItsFloor) {
  SarsaConfig config;
  config.epsilon_start = 0.2;
  config.epsilon_decay = 0.5;
  config.epsilon_min = 0.03;
  config.temperature_start = 2.0;
  config.temperature_decay = 0.5;
  config.temperature_min = 0.3;
  SarsaLambda agent(4, 1, 2, config);
  const SparseFeatures s = one_hot({0});
  agent.start(s);
  agent.step(0.0, s);
  EXPECT_DOUBLE_EQ(agent.epsilon(), 0.2);  // steps do not decay
  agent.end(0.0);
  EXPECT_DOUBLE_EQ(agent.epsilon(), 0.1);
  EXPECT_DOUBLE_EQ(agent.temperature(), 1.0);
  agent.start(s);
  agent.truncate(0.0, s);
  EXPECT_DOUBLE_EQ(agent.epsilon(), 0.05);
  agent.start(s);
  agent.end(0.0);
  EXPECT_DOUBLE_EQ(agent.epsilon(), 0.03);
  EXPECT_DOUBLE_EQ(agent.temperature(), 0.3);
  EXPECT_EQ(agent.episodes(), 3u);
  // A frozen learner neither learns nor decays nor counts.
  agent.set_learning(false);
  agent.start(s);
  agent.end(100.0);
  EXPECT_EQ(agent.episodes(), 3u);
  EXPECT_DOUBLE_EQ(agent.epsilon(), 0.03);
  EXPECT_EQ(agent.q().weight(0, 0), 0.0);
  EXPECT_EQ(agent.q().weight(0, 1), 0.0);
  agent.reset();
  EXPECT_DOUBLE_EQ(agent.epsilon(), 0.2);
  EXPECT_EQ(agent.episodes(), 0u);
}

TEST(SarsaLambdaTest, EpsilonGreedyExploresAtTheConfiguredRate) {
  SarsaConfig config;
  config.epsilon_start = 0.3;
  SarsaLambda agent(4, 1, 4, config, 5, 0);
  agent.q().weight(0, 2) = 1.0;
  agent.set_learning(false);
  const SparseFeatures s = one_hot({0});
  const int samples = 40000;
  int greedy = 0;
  for (int i = 0; i < samples; ++i) greedy += agent.start(s) == 2;
  // P(greedy) = 1 - epsilon + epsilon / 4.
  EXPECT_NEAR(static_cast<double>(greedy) / samples, 0.775, 0.01);
}

TEST(SarsaLambdaTest, SoftmaxFollowsBoltzmannProbabilities) {
  SarsaConfig config;
  config.exploration = Exploration::kSoftmax;
  config.temperature_start = 0.5;
  config.temperature_min = 0.5;
  SarsaLambda agent(4, 1, 3, config, 6, 0);
  agent.q().weight(0, 0) = 0.0;
  agent.q().weight(0, 1) = 0.5;
  agent.q().weight(0, 2) = 1.0;
  agent.set_learning(false);
  const SparseFeatures s = one_hot({0});
  std::vector<int> counts(3, 0);
  const int samples = 60000;
  for (int i = 0; i < samples; ++i) ++counts[agent.start(s)];
  const double z = 1.0 + std::exp(1.0) + std::exp(2.0);
  EXPECT_NEAR(counts[0] / static_cast<double>(samples), 1.0 / z, 0.01);
  EXPECT_NEAR(counts[1] / static_cast<double>(samples), std::exp(1.0) / z, 0.01);
  EXPECT_NEAR(counts[2] / static_cast<double>(samples), std::exp(2.0) / z, 0.01);
}

TEST(SarsaLambdaTest, GreedyTiesAreRandomWhileLearningLowestIndexInAct) {
  SarsaConfig config;
  config.epsilon_start = 0.0;
  SarsaLambda agent(4, 1, 3, config, 8, 0);
  agent.q().weight(0, 0) = -1.0;  // actions 1 and 2 tie
  const SparseFeatures s = one_hot({0});
  agent.set_learning(false);
  std::vector<int> counts(3, 0);
  for (int i = 0; i < 2000; ++i) ++counts[agent.start(s)];
  EXPECT_EQ(counts[0], 0);
  EXPECT_NEAR(counts[1], 1000, 100);
  EXPECT_NEAR(counts[2], 1000, 100);
  EXPECT_EQ(agent.act(s), 1);
}

TEST(DecentralizedSarsaTest, AxesLearnJointlyFromTheSharedReward) {
  // 2-D grid 6 x 6; axis 0 moves x and axis 1 moves y by level - 1 (levels: -1, 0, +1); the goal
  // is the far corner, every step costs -1, so both axes must learn +1 everywhere.
  const int size = 6;
  TileCoderConfig tiles;
  tiles.low = {0.0, 0.0};
  tiles.high = {static_cast<double>(size), static_cast<double>(size)};
  tiles.tiles_per_dim = {size, size};
  tiles.num_tilings = 1;
  const TileCoder coder(tiles);
  // Each axis sees the other's exploration as noise, so it needs steadier exploration and
  // shorter traces than the single corridor learner.
  SarsaConfig config = corridor_config();
  config.alpha = 0.2;
  config.lambda = 0.5;
  config.epsilon_start = 0.3;
  config.epsilon_decay = 0.997;
  DecentralizedSarsa agent(coder.num_features(), coder.max_active(), {3, 3}, config, 77, 0);
  ASSERT_EQ(agent.num_axes(), 2);
  EXPECT_EQ(agent.axis(1).q().num_actions(), 3);
  SparseFeatures phi(coder.max_active());
  auto encode = [&](int x, int y) -> const SparseFeatures& {
    const double s[2] = {x + 0.5, y + 0.5};
    coder.encode(s, phi);
    return phi;
  };
  auto run = [&](int max_steps) {
    int x = 0, y = 0, actions[2];
    agent.start(encode(x, y), actions);
    for (int t = 1;; ++t) {
      x = std::min(size - 1, std::max(0, x + actions[0] - 1));
      y = std::min(size - 1, std::max(0, y + actions[1] - 1));
      if (x == size - 1 && y == size - 1) {
        agent.end(-1.0);
        return t;
      }
      if (t == max_steps) {
        agent.truncate(-1.0, encode(x, y));
        return t;
      }
      agent.step(-1.0, encode(x, y), actions);
    }
  };
  for (int episode = 0; episode < 1500; ++episode) run(200);
  EXPECT_EQ(agent.episodes(), 1500u);
  agent.set_learning(false);
  agent.set_greedy(true);
  EXPECT_EQ(run(200), size - 1);  // diagonal moves only (99 of seeds 1-100 get there)
  int actions[2];
  agent.act(encode(0, 0), actions);
  EXPECT_EQ(actions[0], 2);
  EXPECT_EQ(actions[1], 2);
}

TEST(DecentralizedSarsaTest, EachAxisExploresWithItsOwnStream) {
  SarsaConfig config;
  config.epsilon_start = 1.0;
  DecentralizedSarsa agent(4, 1, {5, 5, 5}, config, 9, 0);
  agent.set_learning(false);
  const SparseFeatures s = one_hot({0});
  std::vector<std::vector<int>> picks(3);
  int actions[3];
  for (int i = 0; i < 50; ++i) {
    agent.start(s, actions);
    for (int axis = 0; axis < 3; ++axis) picks[axis].push_back(actions[axis]);
  }
  EXPECT_NE(picks[0], picks[1]);
  EXPECT_NE(picks[1], picks[2]);
  // Stream 1 of the agent is disjoint from stream 0's axes.
  DecentralizedSarsa other(4, 1, {5, 5, 5}, config, 9, 1);
  other.set_learning(false);
  std::vector<int> other_first;
  for (int i = 0; i < 50; ++i) {
    other.start(s, actions);
    other_first.push_back(actions[0]);
  }
  EXPECT_NE(other_first, picks[1]);
  EXPECT_NE(other_first, picks[0]);
}

void expect_invalid_config(const SarsaConfig& config, const std::string& expected) {
  try {
    SarsaLambda agent(16, 4, 3, config);
    ADD_FAILURE() << "no exception, expected one mentioning: " << expected;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
  }
}

TEST(SarsaLambdaTest, InvalidConfigIsRefusedNamingTheField) {
  // Every declared range and cross-check: test_learner_settings.cpp; the learner applies them.
  SarsaConfig c;
  c.alpha = 0.0;
  expect_invalid_config(c, "agent setting alpha = 0 is out of range (0, 1]");
  c = SarsaConfig{};
  c.epsilon_min = 0.5;
  expect_invalid_config(c, "epsilon_min = 0.5");
  c = SarsaConfig{};
  c.max_traces = 2;
  expect_invalid_config(c, "max_traces = 2");
  try {
    DecentralizedSarsa agent(16, 4, {3, 0}, SarsaConfig{});
    ADD_FAILURE() << "no exception for a 0-level axis";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("levels_per_axis[1] = 0"), std::string::npos);
  }
  EXPECT_THROW(SarsaLambda(16, 17, 3, SarsaConfig{}), std::invalid_argument);
  EXPECT_THROW(LinearQ(16, 0), std::invalid_argument);
}

}  // namespace
