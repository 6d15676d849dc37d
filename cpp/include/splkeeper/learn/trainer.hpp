// The native training and evaluation loop: a task and an agent for E episodes and S seeds,
// entirely in C++, seeds in parallel threads.
//
// Episode e of seed s is played on scene stream (seed, s * 2^32 + e) (e counted from
// first_episode), so every agent evaluated
// with the same seed faces exactly the same shots; the agent of seed s explores with its own
// stream (seed, s). Results are (S x E) arrays in seed-major order.
#pragma once

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <type_traits>
#include <vector>

namespace splkeeper::learn {

// What a run does.
struct RunOptions {
  int episodes = 1000;
  int seeds = 10;
  std::uint64_t seed = 0;
  int max_episode_steps = 300;  // time limit (truncation), steps
  int threads = 0;              // 0 = one per hardware thread, at most one per seed
  bool learn = true;            // false: greedy evaluation (agent.act), no updates
  int first_episode = 0;        // episode e of the run plays scenario first_episode + e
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
  bool stopped = false;                      // the progress callback asked to stop
};

// Called from the calling thread at most every `interval_s` with (episodes done, total, mean
// reward per step over the episodes finished since the last call); returning false stops the
// run after the episodes under way, and the result then holds what was finished.
using ProgressFn = std::function<bool(long long done, long long total, double recent_mean_reward)>;

// Runs episodes of Task with Agent for every seed. `make_task()` and `make_agent(seed_index)`
// (or `make_agent()`) build one each per seed, from worker threads; Metrics is
// tasks::EpisodeMetrics<Task>.
template <class Task, class Agent, class Metrics, class MakeTask, class MakeAgent, class GetWeights>
RunResult run(const RunOptions& options, MakeTask make_task, MakeAgent make_agent, GetWeights get_weights,
              int action_width, const ProgressFn& progress = nullptr, double interval_s = 0.25) {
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
  result.completed.assign(options.seeds, 0);
  std::atomic<bool> stop{false};

  std::atomic<int> next_seed{0};
  std::atomic<long long> done{0};
  std::mutex recent_mutex;
  double recent_reward = 0.0;
  long long recent_steps = 0;
  std::exception_ptr failure;
  std::mutex failure_mutex;

  auto worker = [&]() {
    try {
      for (int s = next_seed++; s < options.seeds; s = next_seed++) {
        Task task = make_task();
        Agent agent = [&] {
          if constexpr (std::is_invocable_v<MakeAgent&, int>) return make_agent(s);
          else return make_agent();
        }();
        agent.seed(options.seed, static_cast<std::uint64_t>(s));
        std::vector<float> obs(static_cast<std::size_t>(Task::kObservationSize));
        std::vector<std::int32_t> action(static_cast<std::size_t>(action_width));
        Metrics metrics;
        for (int e = 0; e < options.episodes && !stop.load(std::memory_order_relaxed); ++e) {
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
        }
        result.weights[s] = get_weights(agent);
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(failure_mutex);
      if (!failure) failure = std::current_exception();
      next_seed = options.seeds;  // the other workers stop at their next seed
    }
  };

  const int hardware = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int threads = std::max(1, std::min(options.threads > 0 ? options.threads : hardware, options.seeds));
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
  const long long total = static_cast<long long>(cells);
  if (progress) {
    // The calling thread reports progress while the workers run.
    for (;;) {
      const bool all_done = done.load() >= total || next_seed.load() >= options.seeds + threads;
      double mean = 0.0;
      {
        std::lock_guard<std::mutex> lock(recent_mutex);
        if (recent_steps > 0) mean = recent_reward / recent_steps;
        recent_reward = 0.0;
        recent_steps = 0;
      }
      if (!progress(done.load(), total, mean)) {
        stop = true;
        result.stopped = true;
        break;
      }
      if (all_done) break;
      const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(interval_s);
      while (std::chrono::steady_clock::now() < deadline && done.load() < total) {
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
        std::lock_guard<std::mutex> lock(failure_mutex);
        if (failure) break;
      }
      std::lock_guard<std::mutex> lock(failure_mutex);
      if (failure) break;
    }
  }
  for (std::thread& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
  return result;
}

}  // namespace splkeeper::learn
