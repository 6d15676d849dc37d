// The native training and evaluation loop: a task and an agent for E episodes and S seeds,
// entirely in C++, seeds in parallel threads.
//
// Episode e of seed s is played on scene stream (seed, s * 2^32 + e) (e counted from
// first_episode), so every agent evaluated with the same seed faces exactly the same shots; the
// agent of seed s explores with its own stream (seed, s). Results are (S x E) arrays in
// seed-major order.
//
// Between episodes a learning agent carries only its weights and its learners' LearnerState
// (traces are cleared per episode), so a seed checkpointed after k episodes and started again
// from that state with first episode k plays on bit for bit as if it had never stopped.
#pragma once

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <type_traits>
#include <vector>

#include "splkeeper/learn/sarsa_lambda.hpp"

namespace splkeeper::learn {

// What a run does: episodes and seeds, the time limit, threads, learning or evaluation, checkpoints.
struct RunOptions {
  int episodes = 1000;
  int seeds = 10;
  std::uint64_t seed = 0;
  int max_episode_steps = 300;  // time limit (truncation), steps
  int threads = 0;              // 0 = one per hardware thread, at most one per seed
  bool learn = true;            // false: greedy evaluation (agent.act), no updates
  int first_episode = 0;        // episode e of the run plays scenario first_episode + e
  int checkpoint_every = 0;     // learning: a checkpoint every N episodes of a seed and at its end; 0 none
};

// What continues a learning seed exactly: episodes finished, weights, every learner's state.
struct SeedState {
  int completed = 0;
  std::vector<double> weights;
  std::vector<LearnerState> learners;
};

// A seed's state after state.completed episodes and the results of episodes [first,
// state.completed) since its previous checkpoint (rows laid out as in RunResult).
struct Checkpoint {
  int seed_index = 0;
  int first = 0;
  bool diverged = false;  // a weight is not finite: the seed stops here
  SeedState state;
  std::vector<double> episode_return;
  std::vector<std::int32_t> episode_length;
  std::vector<double> mean_reward;
  std::vector<double> metrics;
};

// Called on the calling thread with each checkpoint while its seed waits (so a written
// checkpoint is at most one interval behind), and may take its vectors; returning false stops
// the run like progress.
using CheckpointFn = std::function<bool(Checkpoint&)>;

// Checkpoint hooks of a run: where checkpoints go, and the states seeds start from (empty, or
// one per seed; a state with completed == 0 starts its seed afresh).
struct Checkpoints {
  CheckpointFn save;
  std::vector<SeedState> start;
};

// Per-episode results, each (seeds x episodes) row-major; metrics (seeds x episodes x K).
struct RunResult {
  int seeds = 0;
  int episodes = 0;
  int num_metrics = 0;
  std::vector<double> episode_return;
  std::vector<std::int32_t> episode_length;
  std::vector<double> mean_reward;  // return / length: the paper's "mean reward per episode"
  std::vector<double> metrics;
  std::vector<std::vector<double>> weights;  // per seed, for learning agents
  std::vector<int> completed;                // episodes finished per seed (all, unless stopped)
  std::vector<std::vector<LearnerState>> learners;  // per seed, for learning agents
  std::vector<char> diverged;                // per seed: stopped on a non-finite weight
  bool stopped = false;                      // the progress callback asked to stop
};

// Called from the calling thread at most every `interval_s` with (episodes done, total, mean
// reward per step over the episodes finished since the last call); returning false stops the
// run after the episodes under way, and the result then holds what was finished.
using ProgressFn = std::function<bool(long long done, long long total, double recent_mean_reward)>;

// Runs episodes of Task with Agent for every seed. `make_task()` and `make_agent(seed_index)`
// (or `make_agent()`) build one each per seed, from worker threads; Metrics is
// tasks::EpisodeMetrics<Task>. With `checkpoints.save` and options.checkpoint_every, learning
// seeds hand their state over every N episodes and at their end; a diverged seed stops.
template <class Task, class Agent, class Metrics, class MakeTask, class MakeAgent, class GetWeights>
RunResult run(const RunOptions& options, MakeTask make_task, MakeAgent make_agent, GetWeights get_weights,
              int action_width, const ProgressFn& progress = nullptr, double interval_s = 0.25,
              const Checkpoints& checkpoints = {}) {
  RunResult result;
  result.seeds = options.seeds;
  result.episodes = options.episodes;
  result.num_metrics = Metrics::kCount;
  const std::size_t cells = static_cast<std::size_t>(options.seeds) * options.episodes;
  result.episode_return.assign(cells, 0.0);
  result.episode_length.assign(cells, 0);
  result.mean_reward.assign(cells, 0.0);
  result.metrics.assign(cells * Metrics::kCount, 0.0);
  result.weights.resize(options.seeds);
  result.learners.resize(options.seeds);
  result.completed.assign(options.seeds, 0);
  result.diverged.assign(options.seeds, 0);
  std::atomic<bool> stop{false};
  const bool checkpointing = Agent::kLearns && options.learn && checkpoints.save;

  std::atomic<int> next_seed{0};
  std::atomic<long long> done{0};
  std::mutex recent_mutex;
  double recent_reward = 0.0;
  long long recent_steps = 0;
  std::exception_ptr failure;
  std::mutex failure_mutex;
  std::atomic<bool> failed{false};
  // Keeps the first exception (called in a catch handler).
  auto record_failure = [&] {
    std::lock_guard<std::mutex> lock(failure_mutex);
    if (!failure) failure = std::current_exception();
    failed = true;
  };
  // Checkpoints waiting for the calling thread, and the episode count written per seed.
  std::mutex box_mutex;
  std::condition_variable box_changed;
  std::vector<Checkpoint> box;
  std::vector<int> written(static_cast<std::size_t>(options.seeds), 0);
  std::atomic<int> workers_left{0};

  // Hands seed s's state after `completed` episodes to the calling thread and waits until it
  // is saved; returns false when the seed must stop (diverged).
  auto hand_over = [&](int s, const Agent& agent, int first, int completed) {
    Checkpoint c;
    c.seed_index = s;
    c.first = first;
    c.state.completed = completed;
    c.state.weights = get_weights(agent);
    if constexpr (Agent::kLearns) c.state.learners = agent.learner_states();
    for (double w : c.state.weights) c.diverged = c.diverged || !std::isfinite(w);
    const std::size_t row = static_cast<std::size_t>(s) * options.episodes;
    c.episode_return.assign(result.episode_return.begin() + row + first, result.episode_return.begin() + row + completed);
    c.episode_length.assign(result.episode_length.begin() + row + first, result.episode_length.begin() + row + completed);
    c.mean_reward.assign(result.mean_reward.begin() + row + first, result.mean_reward.begin() + row + completed);
    c.metrics.assign(result.metrics.begin() + (row + first) * Metrics::kCount,
                     result.metrics.begin() + (row + completed) * Metrics::kCount);
    const bool diverged = c.diverged;
    std::unique_lock<std::mutex> lock(box_mutex);
    box.push_back(std::move(c));
    box_changed.notify_all();
    box_changed.wait(lock, [&] { return written[static_cast<std::size_t>(s)] >= completed || stop.load(); });
    return !diverged;
  };

  auto worker = [&]() {
    try {
      for (int s = next_seed++; s < options.seeds; s = next_seed++) {
        Task task = make_task();
        Agent agent = [&] {
          if constexpr (std::is_invocable_v<MakeAgent&, int>) return make_agent(s);
          else return make_agent();
        }();
        agent.seed(options.seed, static_cast<std::uint64_t>(s));
        int first = 0;
        if constexpr (Agent::kLearns) {
          if (static_cast<std::size_t>(s) < checkpoints.start.size() && checkpoints.start[s].completed > 0) {
            const SeedState& start = checkpoints.start[static_cast<std::size_t>(s)];
            agent.set_weights(start.weights.data());
            agent.set_learner_states(start.learners.data());
            first = std::min(start.completed, options.episodes);
            result.completed[s] = first;
            done += first;
          }
        }
        int saved = first;
        std::vector<float> obs(static_cast<std::size_t>(Task::kObservationSize));
        std::vector<std::int32_t> action(static_cast<std::size_t>(action_width));
        Metrics metrics;
        for (int e = first; e < options.episodes && !stop.load(std::memory_order_relaxed); ++e) {
          const auto scenario = static_cast<std::uint64_t>(options.first_episode) + static_cast<std::uint64_t>(e);
          task.seed(options.seed, (static_cast<std::uint64_t>(s) << 32) | scenario);
          task.reset(obs.data());
          metrics.begin(task);
          if (options.learn) agent.start(task, obs.data(), action.data());
          else agent.act(task, obs.data(), action.data());
          double episode_return = 0.0;
          int length = 0;
          for (;;) {
            bool terminated = false;
            const double reward = task.step(action.data(), obs.data(), &terminated);
            metrics.on_step(task, action.data(), reward);
            episode_return += reward;
            ++length;
            const bool truncated = !terminated && length >= options.max_episode_steps;
            if (terminated || truncated) {
              if (options.learn) agent.end(task, reward, terminated, obs.data());
              break;
            }
            if (options.learn) agent.step(task, reward, obs.data(), action.data());
            else agent.act(task, obs.data(), action.data());
          }
          const std::size_t cell = static_cast<std::size_t>(s) * options.episodes + e;
          result.episode_return[cell] = episode_return;
          result.episode_length[cell] = length;
          result.mean_reward[cell] = episode_return / length;
          metrics.finish(task, result.metrics.data() + cell * Metrics::kCount);
          {
            std::lock_guard<std::mutex> lock(recent_mutex);
            recent_reward += episode_return;
            recent_steps += length;
          }
          result.completed[s] = e + 1;
          ++done;
          const bool due = e + 1 == options.episodes ||
                           (options.checkpoint_every > 0 && (e + 1) % options.checkpoint_every == 0);
          if (checkpointing && due) {
            const bool finite = hand_over(s, agent, saved, e + 1);
            saved = e + 1;
            if (!finite) {
              result.diverged[s] = 1;
              break;
            }
          }
        }
        result.weights[s] = get_weights(agent);
        if constexpr (Agent::kLearns) {
          result.learners[s] = agent.learner_states();
          for (double w : result.weights[s]) result.diverged[s] = result.diverged[s] || !std::isfinite(w);
        }
      }
    } catch (...) {
      record_failure();
      next_seed = options.seeds;  // the other workers stop at their next seed
    }
    std::lock_guard<std::mutex> lock(box_mutex);
    --workers_left;
    box_changed.notify_all();
  };

  const int hardware = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int threads = std::max(1, std::min(options.threads > 0 ? options.threads : hardware, options.seeds));
  workers_left = threads;
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
  // Stops every worker, including those waiting for their checkpoint to be saved.
  auto halt = [&] {
    std::lock_guard<std::mutex> lock(box_mutex);
    stop = true;
    result.stopped = true;
    box_changed.notify_all();
  };
  if (progress || checkpointing) {
    // The calling thread saves checkpoints and reports progress while the workers run; what a
    // callback throws stops the workers and reaches the caller once they are joined.
    try {
      for (;;) {
        const bool all_done = workers_left.load() == 0;
        std::vector<Checkpoint> taken;
        {
          std::lock_guard<std::mutex> lock(box_mutex);
          taken.swap(box);
        }
        bool keep_going = true;
        for (Checkpoint& c : taken) keep_going = keep_going && checkpoints.save(c);
        {
          std::lock_guard<std::mutex> lock(box_mutex);
          for (const Checkpoint& c : taken) written[static_cast<std::size_t>(c.seed_index)] = c.state.completed;
          box_changed.notify_all();
        }
        if (keep_going && progress) {
          double mean = 0.0;
          {
            std::lock_guard<std::mutex> lock(recent_mutex);
            if (recent_steps > 0) mean = recent_reward / recent_steps;
            recent_reward = 0.0;
            recent_steps = 0;
          }
          keep_going = progress(done.load(), static_cast<long long>(cells), mean);
        }
        if (!keep_going) {
          halt();
          break;
        }
        if (all_done || failed.load()) break;
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(interval_s);
        std::unique_lock<std::mutex> lock(box_mutex);
        box_changed.wait_until(lock, deadline,
                               [&] { return !box.empty() || workers_left.load() == 0 || failed.load(); });
      }
    } catch (...) {
      record_failure();
    }
    if (failed.load()) halt();
  }
  for (std::thread& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
  return result;
}

}  // namespace splkeeper::learn
