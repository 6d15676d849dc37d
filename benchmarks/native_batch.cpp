// The batch envs stepped directly in C++ (no Python, no bindings), 1024 scenes on one thread:
// the core's share of a batch step, for A/Bs of the core between commits, where the Python
// benchmarks' noise is larger than the change. One figure per run, as one JSON object:
//
//   g++ -std=c++17 -O3 -DNDEBUG -ffp-contract=off -fno-math-errno -fno-trapping-math -pthread \
//       -Icpp/include benchmarks/native_batch.cpp -o /tmp/native_batch
//   taskset -c 1 /tmp/native_batch catch      # or: stand (never blocking), random, position
//
// `random` blocks with p = 1/2, so that an episode ends about every other step: resets, the
// lanes' adopt and release and the outcome's play-out dominate it, as under a random policy.
//
// Build the same file against another commit's cpp/include and run the two alternately.
#include <chrono>
#include <cstdio>
#include <cstring>
#include <vector>
#include "splkeeper/tasks/batch_env.hpp"
#include "splkeeper/sim/rng.hpp"
using namespace splkeeper;
// Steps/s of `steps` timed batch steps; kind 0: keeper-like (a block with p = 1/30), 1: never
// blocking, 2: uniformly random joint walk commands, 3: uniformly random catch actions.
template <class Env>
double rate(Env& env, int obs_size, int width, int steps, int kind) {
  const int n = env.num_envs();
  std::vector<float> obs(n * obs_size); std::vector<double> rew(n); std::vector<char> term(n), trunc(n);
  std::vector<std::int32_t> outc(n), act(n * width);
  env.seed(1);
  env.reset(obs.data());
  sim::Rng rng; rng.seed(5, 0);
  tasks::BatchOutput out{obs.data(), rew.data(), reinterpret_cast<bool*>(term.data()), reinterpret_cast<bool*>(trunc.data()), outc.data()};
  auto fill = [&] {
    for (int i = 0; i < n * width; ++i)
      act[i] = kind == 0 ? (rng.uniform() < 1.0 / 30 ? 1 : 0) : kind == 1 ? 0 : kind == 3 ? (rng.uniform() < 0.5 ? 1 : 0)
                                                                            : static_cast<int>(rng.uniform() * 125);
  };
  for (int s = 0; s < 50; ++s) { fill(); env.step(act.data(), out); }
  double total = 0;
  for (int s = 0; s < steps; ++s) {
    fill();
    auto t0 = std::chrono::steady_clock::now();
    env.step(act.data(), out);
    total += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  return double(n) * steps / total;
}
int main(int argc, char** argv) {
  const char* which = argc > 1 ? argv[1] : "";
  const int catch_kind = !std::strcmp(which, "catch") ? 0 : !std::strcmp(which, "stand") ? 1 : !std::strcmp(which, "random") ? 3 : -1;
  if (catch_kind < 0 && std::strcmp(which, "position")) {
    std::fprintf(stderr, "usage: native_batch catch|stand|random|position (got '%s')\n", which);
    return 2;
  }
  const int n = 1024;
  if (catch_kind >= 0) {
    tasks::BatchEnv<tasks::CatchTask> env(n, tasks::kCatchObservationSize, 300, sim::SceneConfig{}, tasks::CatchConfig{});
    std::printf("{\"%s_batch_steps_per_s\": %.6g}\n", which, rate(env, tasks::kCatchObservationSize, 1, 1500, catch_kind));
  } else {
    tasks::BatchEnv<tasks::PositionTask> env(n, tasks::kPositionObservationSize, 200, sim::SceneConfig{}, tasks::PositionConfig{}, true);
    std::printf("{\"position_batch_steps_per_s\": %.6g}\n", rate(env, tasks::kPositionObservationSize, 1, 400, 2));
  }
}
