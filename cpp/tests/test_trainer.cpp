// The native trainer (learn::run) with SARSA(lambda) agents on the catching task: results that
// depend on the seed alone (not on the thread count), the same scenarios for every agent of a
// seed, the progress callback (reporting, stopping early with what was finished), worker errors,
// greedy evaluation, and learning that beats the keeper that always stands.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <thread>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <map>
#include <mutex>
#include <numeric>
#include <stdexcept>
#include <utility>
#include <vector>

#include "splkeeper/agents/catch_baselines.hpp"
#include "splkeeper/agents/sarsa_agent.hpp"
#include "splkeeper/learn/features.hpp"
#include "splkeeper/learn/observation_transform.hpp"
#include "splkeeper/learn/sarsa_lambda.hpp"
#include "splkeeper/learn/trainer.hpp"
#include "splkeeper/sim/scene.hpp"
#include "splkeeper/tasks/catch.hpp"
#include "splkeeper/tasks/metrics.hpp"

namespace {

namespace agents = splkeeper::agents;
namespace learn = splkeeper::learn;
namespace sim = splkeeper::sim;
namespace tasks = splkeeper::tasks;

using CatchMetrics = tasks::EpisodeMetrics<tasks::CatchTask>;
constexpr int kShotOnTarget = 4;  // column of CatchMetrics::kNames

// The learner of these tests: 8 tilings of 8 tiles over Table I's bounds, the library's defaults.
learn::FeatureCoder catch_coder() {
  learn::TileCoderConfig tiles;
  tiles.low.assign(tasks::kCatchObservationLow, tasks::kCatchObservationLow + tasks::kCatchObservationSize);
  tiles.high.assign(tasks::kCatchObservationHigh, tasks::kCatchObservationHigh + tasks::kCatchObservationSize);
  tiles.tiles_per_dim.assign(tasks::kCatchObservationSize, 8);
  tiles.num_tilings = 8;
  return learn::FeatureCoder(learn::TileCoder(tiles));
}

agents::SarsaAgent make_sarsa() {
  return agents::SarsaAgent(catch_coder(), learn::ObservationTransform(tasks::kCatchObservationSize),
                            tasks::kCatchNumActions, learn::SarsaConfig{});
}

template <class Agent>
std::vector<double> weights_of(const Agent& agent) {
  std::vector<double> w;
  if constexpr (Agent::kLearns) {
    w.resize(agent.num_weights());
    agent.get_weights(w.data());
  }
  return w;
}

learn::RunOptions options(int episodes, int seeds, std::uint64_t seed, int threads) {
  learn::RunOptions o;
  o.episodes = episodes;
  o.seeds = seeds;
  o.seed = seed;
  o.threads = threads;
  return o;
}

// Runs catching episodes with agents from make_agent (one per seed).
template <class Agent, class MakeAgent>
learn::RunResult run_catch(const learn::RunOptions& o, MakeAgent make_agent, const learn::ProgressFn& progress = nullptr,
                           double interval_s = 0.25) {
  const sim::SceneConfig scene;
  const tasks::CatchConfig config;
  auto make_task = [&] { return tasks::CatchTask(scene, config); };
  return learn::run<tasks::CatchTask, Agent, CatchMetrics>(o, make_task, make_agent, weights_of<Agent>, 1, progress,
                                                           interval_s);
}

learn::RunResult run_sarsa(const learn::RunOptions& o, const learn::ProgressFn& progress = nullptr) {
  return run_catch<agents::SarsaAgent>(o, make_sarsa, progress);
}

learn::RunResult run_stand(const learn::RunOptions& o) {
  return run_catch<agents::AlwaysStand>(o, [] { return agents::AlwaysStand(); });
}

// Bitwise equality of doubles, so NaN metrics (e.g. block_time_s without a block) compare equal.
bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

void expect_same(const learn::RunResult& a, const learn::RunResult& b) {
  EXPECT_TRUE(same_bits(a.episode_return, b.episode_return));
  EXPECT_EQ(a.episode_length, b.episode_length);
  EXPECT_TRUE(same_bits(a.mean_reward, b.mean_reward));
  EXPECT_TRUE(same_bits(a.metrics, b.metrics));
  ASSERT_EQ(a.weights.size(), b.weights.size());
  for (std::size_t s = 0; s < a.weights.size(); ++s) EXPECT_TRUE(same_bits(a.weights[s], b.weights[s])) << "seed " << s;
  EXPECT_EQ(a.completed, b.completed);
  EXPECT_EQ(a.stopped, b.stopped);
}

// Reward per decision over episodes [first, last) of every seed.
double reward_per_step(const learn::RunResult& r, int first, int last) {
  double reward = 0.0;
  long long steps = 0;
  for (int s = 0; s < r.seeds; ++s) {
    for (int e = first; e < last; ++e) {
      const std::size_t cell = static_cast<std::size_t>(s) * r.episodes + e;
      reward += r.episode_return[cell];
      steps += r.episode_length[cell];
    }
  }
  return reward / static_cast<double>(steps);
}

// ---------------------------------------------------------------------------------------------
// Result layout
// ---------------------------------------------------------------------------------------------

TEST(Trainer, ResultsAreSeedMajorArraysOfEveryEpisode) {
  const learn::RunResult r = run_sarsa(options(25, 3, 1, 1));
  EXPECT_EQ(r.seeds, 3);
  EXPECT_EQ(r.episodes, 25);
  EXPECT_EQ(r.num_metrics, CatchMetrics::kCount);
  ASSERT_EQ(r.episode_return.size(), 75u);
  ASSERT_EQ(r.episode_length.size(), 75u);
  ASSERT_EQ(r.mean_reward.size(), 75u);
  ASSERT_EQ(r.metrics.size(), 75u * CatchMetrics::kCount);
  EXPECT_EQ(r.completed, (std::vector<int>{25, 25, 25}));
  EXPECT_FALSE(r.stopped);
  ASSERT_EQ(r.weights.size(), 3u);
  for (const auto& w : r.weights) EXPECT_EQ(w.size(), make_sarsa().num_weights());
  for (std::size_t i = 0; i < 75; ++i) {
    EXPECT_GE(r.episode_length[i], 1);
    EXPECT_LE(r.episode_length[i], 300);
    EXPECT_DOUBLE_EQ(r.mean_reward[i], r.episode_return[i] / r.episode_length[i]);
    // The paper reward is +-1 per decision.
    EXPECT_LE(std::abs(r.episode_return[i]), r.episode_length[i]);
  }
  // Hand-coded keepers return no weights.
  for (const auto& w : run_stand(options(3, 2, 1, 1)).weights) EXPECT_TRUE(w.empty());
}

// ---------------------------------------------------------------------------------------------
// Determinism
// ---------------------------------------------------------------------------------------------

TEST(Trainer, LearningIsDeterministicPerSeedRegardlessOfThreads) {
  const learn::RunResult one = run_sarsa(options(150, 3, 7, 1));
  expect_same(one, run_sarsa(options(150, 3, 7, 1)));
  expect_same(one, run_sarsa(options(150, 3, 7, 2)));
  expect_same(one, run_sarsa(options(150, 3, 7, 3)));
  expect_same(one, run_sarsa(options(150, 3, 7, 0)));  // one per hardware thread
  // More threads than seeds are capped at one per seed.
  expect_same(one, run_sarsa(options(150, 3, 7, 16)));
}

TEST(Trainer, SeedSOfARunIsTheSameWhateverTheOtherSeeds) {
  const learn::RunResult three = run_sarsa(options(60, 3, 7, 2));
  const learn::RunResult one = run_sarsa(options(60, 1, 7, 1));
  const std::vector<double> first(three.episode_return.begin(), three.episode_return.begin() + 60);
  EXPECT_TRUE(same_bits(first, one.episode_return));
  EXPECT_TRUE(same_bits(three.weights[0], one.weights[0]));
}

TEST(Trainer, AnotherSeedGivesOtherResults) {
  const learn::RunResult a = run_sarsa(options(60, 2, 7, 1));
  const learn::RunResult b = run_sarsa(options(60, 2, 8, 1));
  EXPECT_NE(a.episode_return, b.episode_return);
  EXPECT_FALSE(same_bits(a.weights[0], b.weights[0]));
  // The seeds of one run differ from each other too.
  EXPECT_NE(std::vector<double>(a.episode_return.begin(), a.episode_return.begin() + 60),
            std::vector<double>(a.episode_return.begin() + 60, a.episode_return.end()));
}

// ---------------------------------------------------------------------------------------------
// The same scenarios for every agent
// ---------------------------------------------------------------------------------------------

// Wraps an agent and records the first observation of every episode, keyed by (seed, episode).
template <class Inner>
class Recording {
 public:
  static constexpr bool kLearns = Inner::kLearns;
  using Log = std::map<std::pair<std::uint64_t, int>, std::vector<float>>;

  Recording(Inner inner, Log* log, std::mutex* mutex) : inner_(std::move(inner)), log_(log), mutex_(mutex) {}

  void seed(std::uint64_t seed, std::uint64_t stream) {
    inner_.seed(seed, stream);
    stream_ = stream;
    episode_ = 0;
  }
  void start(const tasks::CatchTask& task, const float* obs, std::int32_t* action) {
    record(obs);
    inner_.start(task, obs, action);
  }
  void step(const tasks::CatchTask& task, double reward, const float* obs, std::int32_t* action) {
    inner_.step(task, reward, obs, action);
  }
  void end(const tasks::CatchTask& task, double reward, bool terminated, const float* obs) {
    inner_.end(task, reward, terminated, obs);
  }
  void act(const tasks::CatchTask& task, const float* obs, std::int32_t* action) const {
    inner_.act(task, obs, action);
  }
  std::size_t num_weights() const { return inner_.num_weights(); }
  void get_weights(double* out) const { inner_.get_weights(out); }
  void set_weights(const double* in) { inner_.set_weights(in); }
  std::vector<learn::LearnerState> learner_states() const { return inner_.learner_states(); }
  void set_learner_states(const learn::LearnerState* in) { inner_.set_learner_states(in); }

 private:
  void record(const float* obs) {
    std::lock_guard<std::mutex> lock(*mutex_);
    (*log_)[{stream_, episode_++}] = std::vector<float>(obs, obs + tasks::kCatchObservationSize);
  }

  Inner inner_;
  Log* log_;
  std::mutex* mutex_;
  std::uint64_t stream_ = 0;
  int episode_ = 0;
};

TEST(Trainer, EveryAgentOfASeedFacesTheSameEpisodes) {
  const learn::RunOptions o = options(80, 2, 11, 2);
  std::mutex mutex;
  Recording<agents::SarsaAgent>::Log sarsa_log;
  Recording<agents::AlwaysStand>::Log stand_log;
  Recording<agents::AlwaysBlock>::Log block_log;
  const learn::RunResult sarsa = run_catch<Recording<agents::SarsaAgent>>(
      o, [&] { return Recording<agents::SarsaAgent>(make_sarsa(), &sarsa_log, &mutex); });
  const learn::RunResult stand = run_catch<Recording<agents::AlwaysStand>>(
      o, [&] { return Recording<agents::AlwaysStand>(agents::AlwaysStand(), &stand_log, &mutex); });
  const learn::RunResult block = run_catch<Recording<agents::AlwaysBlock>>(
      o, [&] { return Recording<agents::AlwaysBlock>(agents::AlwaysBlock(), &block_log, &mutex); });
  ASSERT_EQ(sarsa_log.size(), 160u);
  EXPECT_EQ(sarsa_log, stand_log);
  EXPECT_EQ(sarsa_log, block_log);
  // The shots, too: whether the kick would cross the goal mouth is decided at reset.
  int on_target = 0;
  for (std::size_t cell = 0; cell < 160; ++cell) {
    const double shot = stand.metrics[cell * CatchMetrics::kCount + kShotOnTarget];
    EXPECT_EQ(sarsa.metrics[cell * CatchMetrics::kCount + kShotOnTarget], shot) << cell;
    EXPECT_EQ(block.metrics[cell * CatchMetrics::kCount + kShotOnTarget], shot) << cell;
    on_target += shot == 1.0;
  }
  EXPECT_GT(on_target, 10);
  EXPECT_LT(on_target, 150);
  // Episodes differ from one another (the scenario stream moves on).
  EXPECT_NE(sarsa_log.at({0, 0}), sarsa_log.at({0, 1}));
  EXPECT_NE(sarsa_log.at({0, 0}), sarsa_log.at({1, 0}));
}

// ---------------------------------------------------------------------------------------------
// Progress
// ---------------------------------------------------------------------------------------------

TEST(Trainer, ProgressIsReportedUpToTheTotal) {
  std::vector<long long> done;
  long long total_seen = 0;
  const learn::RunResult r = run_sarsa(options(3000, 2, 1, 2), [&](long long d, long long total, double mean) {
    done.push_back(d);
    total_seen = total;
    EXPECT_TRUE(std::isfinite(mean));
    EXPECT_LE(std::abs(mean), 1.0);
    return true;
  });
  ASSERT_FALSE(done.empty());
  EXPECT_EQ(total_seen, 6000);
  EXPECT_TRUE(std::is_sorted(done.begin(), done.end()));
  EXPECT_EQ(done.back(), 6000);
  EXPECT_FALSE(r.stopped);
  EXPECT_EQ(r.completed, (std::vector<int>{3000, 3000}));
}

TEST(Trainer, ProgressReturningFalseStopsEarlyWithWhatWasFinished) {
  const int episodes = 200'000;  // seconds of work; the run must stop at once
  int calls = 0;
  const learn::RunResult r = run_sarsa(options(episodes, 2, 3, 2), [&](long long, long long total, double) {
    EXPECT_EQ(total, 2LL * episodes);
    ++calls;
    return false;
  });
  EXPECT_EQ(calls, 1);
  EXPECT_TRUE(r.stopped);
  ASSERT_EQ(r.completed.size(), 2u);
  for (int s = 0; s < 2; ++s) {
    const int completed = r.completed[static_cast<std::size_t>(s)];
    EXPECT_GE(completed, 0);
    EXPECT_LT(completed, episodes);
    const std::size_t row = static_cast<std::size_t>(s) * episodes;
    for (int e = 0; e < completed; ++e) ASSERT_GE(r.episode_length[row + e], 1) << "seed " << s << " episode " << e;
    for (int e = completed; e < std::min(episodes, completed + 1000); ++e) ASSERT_EQ(r.episode_length[row + e], 0);
    EXPECT_EQ(r.weights[static_cast<std::size_t>(s)].size(), make_sarsa().num_weights());
  }
}

TEST(Trainer, ProgressStopsAfterSomeWorkWithCountsThatAddUp) {
  const int episodes = 200'000;
  long long seen = 0;
  const learn::RunResult r = run_catch<agents::SarsaAgent>(
      options(episodes, 2, 3, 2), make_sarsa,
      [&](long long done, long long, double) {
        seen = done;
        return done < 2000;
      },
      0.02);
  EXPECT_TRUE(r.stopped);
  const long long completed = std::accumulate(r.completed.begin(), r.completed.end(), 0LL);
  EXPECT_GE(completed, seen);  // the episodes under way when it stopped finish, too
  EXPECT_GE(seen, 2000);
  EXPECT_LT(completed, 2LL * episodes);
}

// An agent that fails during a chosen episode, to check that worker errors reach the caller.
class Failing {
 public:
  static constexpr bool kLearns = false;
  void seed(std::uint64_t, std::uint64_t stream) { stream_ = stream; }
  void start(const tasks::CatchTask&, const float*, std::int32_t* action) {
    if (stream_ == 1 && ++episodes_ == 5) throw std::runtime_error("agent failed");
    action[0] = tasks::kActionStand;
  }
  void step(const tasks::CatchTask&, double, const float*, std::int32_t* action) { action[0] = tasks::kActionStand; }
  void end(const tasks::CatchTask&, double, bool, const float*) {}
  void act(const tasks::CatchTask&, const float*, std::int32_t* action) const { action[0] = tasks::kActionStand; }

 private:
  std::uint64_t stream_ = 0;
  int episodes_ = 0;
};

TEST(Trainer, AWorkerErrorReachesTheCaller) {
  for (int threads : {1, 2}) {
    EXPECT_THROW(run_catch<Failing>(options(20, 3, 0, threads), [] { return Failing(); }), std::runtime_error);
    EXPECT_THROW(run_catch<Failing>(options(20, 3, 0, threads), [] { return Failing(); },
                                    [](long long, long long, double) { return true; }, 0.01),
                 std::runtime_error);
  }
}

// ---------------------------------------------------------------------------------------------
// Learning and greedy evaluation
// ---------------------------------------------------------------------------------------------

TEST(Trainer, ATrainedAgentBeatsAlwaysStandOnThePaperReward) {
  ASSERT_EQ(tasks::CatchConfig{}.reward, static_cast<int>(tasks::CatchReward::kPaper));
  const int episodes = 1000;
  const learn::RunResult sarsa = run_sarsa(options(episodes, 2, 0, 2));
  const learn::RunResult stand = run_stand(options(episodes, 2, 0, 2));
  const double learned = reward_per_step(sarsa, episodes - 200, episodes);
  const double standing = reward_per_step(stand, episodes - 200, episodes);
  // Measured: about 0.50 per decision after 1000 episodes against 0.15 for standing.
  EXPECT_GT(learned, standing + 0.1) << "learned " << learned << ", always stand " << standing;
  std::printf("reward per decision, last 200 episodes: learned %.3f, always stand %.3f\n", learned, standing);
  EXPECT_GT(learned, reward_per_step(sarsa, 0, 100)) << "it improved on its first episodes";
}

TEST(Trainer, GreedyEvaluationUsesTheWeightsAndLearnsNothing) {
  const learn::RunResult trained = run_sarsa(options(1000, 1, 0, 1));
  const std::vector<double>& w = trained.weights[0];
  auto make_trained = [&] {
    agents::SarsaAgent agent = make_sarsa();
    agent.set_weights(w.data());
    return agent;
  };
  learn::RunOptions evaluate = options(300, 2, 42, 2);
  evaluate.learn = false;
  const learn::RunResult greedy = run_catch<agents::SarsaAgent>(evaluate, make_trained);
  for (const auto& after : greedy.weights) EXPECT_TRUE(same_bits(after, w));
  expect_same(greedy, run_catch<agents::SarsaAgent>(evaluate, make_trained));
  const double greedy_reward = reward_per_step(greedy, 0, 300);
  const double stand_reward = reward_per_step(run_stand(options(300, 2, 42, 2)), 0, 300);
  EXPECT_GT(greedy_reward, stand_reward);
  // The untrained (all-zero) table acts otherwise.
  const learn::RunResult untrained = run_catch<agents::SarsaAgent>(evaluate, make_sarsa);
  EXPECT_NE(untrained.episode_return, greedy.episode_return);
}

TEST(Trainer, TheTimeLimitCutsEpisodes) {
  learn::RunOptions o = options(50, 1, 5, 1);
  o.max_episode_steps = 3;
  const learn::RunResult r = run_stand(o);
  for (std::int32_t length : r.episode_length) EXPECT_LE(length, 3);
  EXPECT_GT(std::count(r.episode_length.begin(), r.episode_length.end(), 3), 40);
}

TEST(Trainer, FirstEpisodeShiftsTheScenarios) {
  const learn::RunResult whole = run_stand(options(20, 2, 9, 1));
  learn::RunOptions o = options(5, 2, 9, 1);
  o.first_episode = 15;
  const learn::RunResult tail = run_stand(o);
  for (int s = 0; s < 2; ++s)
    for (int e = 0; e < 5; ++e)
      EXPECT_EQ(tail.episode_return[static_cast<std::size_t>(s) * 5 + e],
                whole.episode_return[static_cast<std::size_t>(s) * 20 + 15 + e]);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Checkpoints, resume and the divergence guard
// ---------------------------------------------------------------------------------------------

learn::RunResult run_sarsa_with(const learn::RunOptions& o, const learn::Checkpoints& checkpoints,
                                const learn::ProgressFn& progress = nullptr, double interval_s = 0.25,
                                const learn::SarsaConfig& config = learn::SarsaConfig{}) {
  const sim::SceneConfig scene;
  const tasks::CatchConfig catch_config;
  auto make_task = [&] { return tasks::CatchTask(scene, catch_config); };
  auto make_agent = [&] {
    return agents::SarsaAgent(catch_coder(), learn::ObservationTransform(tasks::kCatchObservationSize),
                              tasks::kCatchNumActions, config);
  };
  return learn::run<tasks::CatchTask, agents::SarsaAgent, CatchMetrics>(o, make_task, make_agent,
                                                                        weights_of<agents::SarsaAgent>, 1, progress,
                                                                        interval_s, checkpoints);
}

// Bitwise equality of cells [first, last) of seed s in two results.
void expect_same_episodes(const learn::RunResult& a, const learn::RunResult& b, int s, int first, int last) {
  for (int e = first; e < last; ++e) {
    const std::size_t cell = static_cast<std::size_t>(s) * a.episodes + e;
    ASSERT_EQ(std::memcmp(&a.episode_return[cell], &b.episode_return[cell], sizeof(double)), 0) << s << ", " << e;
    ASSERT_EQ(a.episode_length[cell], b.episode_length[cell]) << s << ", " << e;
    ASSERT_EQ(std::memcmp(&a.metrics[cell * CatchMetrics::kCount], &b.metrics[cell * CatchMetrics::kCount],
                          CatchMetrics::kCount * sizeof(double)), 0) << s << ", " << e;
  }
}

bool same_learners(const std::vector<learn::LearnerState>& a, const std::vector<learn::LearnerState>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::memcmp(a[i].rng.words, b[i].rng.words, sizeof a[i].rng.words) != 0 || a[i].epsilon != b[i].epsilon ||
        a[i].temperature != b[i].temperature || a[i].episodes != b[i].episodes)
      return false;
  }
  return true;
}

TEST(Trainer, ASeedStartedFromItsStoppedStateEndsBitIdenticalToTheRunNeverStopped) {
  const learn::RunOptions o = options(60, 3, 11, 2);
  const learn::RunResult whole = run_sarsa(o);
  learn::RunOptions every = o;
  every.checkpoint_every = 7;
  learn::Checkpoints stop_at_first;
  stop_at_first.save = [](const learn::Checkpoint&) { return false; };
  const learn::RunResult stopped = run_sarsa_with(every, stop_at_first);
  ASSERT_TRUE(stopped.stopped);
  learn::Checkpoints from;
  for (int s = 0; s < o.seeds; ++s)
    from.start.push_back({stopped.completed[s], stopped.weights[s], stopped.learners[s]});
  const learn::RunResult resumed = run_sarsa_with(o, from);
  for (int s = 0; s < o.seeds; ++s) {
    const int k = stopped.completed[s];
    EXPECT_LT(k, o.episodes);
    expect_same_episodes(stopped, whole, s, 0, k);
    expect_same_episodes(resumed, whole, s, k, o.episodes);
    EXPECT_TRUE(same_bits(resumed.weights[s], whole.weights[s])) << "seed " << s << " stopped after " << k;
    EXPECT_TRUE(same_learners(resumed.learners[s], whole.learners[s]));
    EXPECT_EQ(resumed.completed[s], o.episodes);
  }
}

TEST(Trainer, CheckpointsComeEveryIntervalAndAtTheEndWithTheirRows) {
  learn::RunOptions o = options(25, 2, 4, 2);
  o.checkpoint_every = 10;
  std::map<int, std::vector<int>> seen;
  learn::Checkpoints hooks;
  hooks.save = [&](const learn::Checkpoint& c) {
    EXPECT_EQ(static_cast<int>(c.episode_length.size()), c.state.completed - c.first);
    EXPECT_EQ(c.metrics.size(), c.episode_length.size() * CatchMetrics::kCount);
    EXPECT_FALSE(c.diverged);
    seen[c.seed_index].push_back(c.state.completed);
    return true;
  };
  const learn::RunResult r = run_sarsa_with(o, hooks);
  EXPECT_FALSE(r.stopped);
  EXPECT_EQ(seen[0], (std::vector<int>{10, 20, 25}));
  EXPECT_EQ(seen[1], (std::vector<int>{10, 20, 25}));
}

TEST(Trainer, AWorkerNeverRunsMoreThanOneIntervalAheadOfItsSavedCheckpoint) {
  learn::RunOptions o = options(200, 1, 4, 1);
  o.checkpoint_every = 10;
  long long saved = 0, worst = 0;
  learn::Checkpoints hooks;
  hooks.save = [&](const learn::Checkpoint& c) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));  // a slow disk
    saved = c.state.completed;
    return true;
  };
  run_sarsa_with(o, hooks, [&](long long done, long long, double) {
    worst = std::max(worst, done - saved);
    return true;
  }, 0.001);
  EXPECT_EQ(saved, 200);
  EXPECT_LE(worst, 10);
}

TEST(Trainer, ASeedWhoseWeightsBecomeNonFiniteIsStoppedAtItsCheckpoint) {
  learn::SarsaConfig diverging;
  diverging.alpha = 1.0;
  diverging.gamma = 1.0;
  diverging.lambda = 1.0;
  diverging.trace = learn::TraceType::kAccumulating;
  diverging.initial_weight = 1e308;  // Q(s, a) over 8 tilings overflows: the first update is NaN
  learn::RunOptions o = options(100, 1, 0, 1);
  o.checkpoint_every = 5;
  std::vector<learn::Checkpoint> seen;
  learn::Checkpoints hooks;
  hooks.save = [&](const learn::Checkpoint& c) {
    seen.push_back(c);
    return true;
  };
  const learn::RunResult r = run_sarsa_with(o, hooks, nullptr, 0.25, diverging);
  ASSERT_FALSE(seen.empty());
  EXPECT_TRUE(seen.back().diverged);
  for (std::size_t i = 0; i + 1 < seen.size(); ++i) EXPECT_FALSE(seen[i].diverged);
  EXPECT_TRUE(r.diverged[0]);
  EXPECT_EQ(r.completed[0], seen.back().state.completed);
  EXPECT_LT(r.completed[0], o.episodes);
}
