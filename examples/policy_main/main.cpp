// The runtime with no Python: reads observations (float32 rows, raw, on stdin) and writes the
// greedy actions (int32 rows of action_width, raw, on stdout) of a policy file given as the first
// argument, or of a policy compiled in from a header of `splkeeper export --format header`:
//
//   c++ -std=c++17 -O2 -I cpp/include examples/policy_main/main.cpp -o policy_main
//   ./policy_main catch.splkpol < observations.f32 > actions.i32
//   c++ -std=c++17 -O2 -I cpp/include -DSPLKEEPER_POLICY_HEADER='"catch_policy.hpp"' \
//       -DSPLKEEPER_POLICY_NAMESPACE=catch_policy examples/policy_main/main.cpp -o policy_main
//   ./policy_main < observations.f32 > actions.i32
//
// The tests use it to check compiled-in headers against Python's greedy act.
#include <cstdint>
#include <cstdio>
#include <vector>

#include "splkeeper/deploy/policy.hpp"
#ifdef SPLKEEPER_POLICY_HEADER
#include SPLKEEPER_POLICY_HEADER
#endif

int main(int argc, char** argv) {
  splkeeper::deploy::Policy policy;
#ifdef SPLKEEPER_POLICY_HEADER
  (void)argc, (void)argv;
  policy.load(SPLKEEPER_POLICY_NAMESPACE::kPolicy);
#else
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s POLICY_FILE < observations.f32 > actions.i32\n", argv[0]);
    return 2;
  }
  policy.load_file(argv[1]);
#endif
  if (!policy.loaded()) {
    std::fprintf(stderr, "error: %s\n", policy.error_message());
    return 1;
  }
  const std::size_t dims = policy.data().observation_size;
  std::vector<float> obs(dims);
  std::int32_t action[splkeeper::deploy::kMaxLearners];
  while (std::fread(obs.data(), sizeof(float), dims, stdin) == dims) {
    policy.decide(obs.data(), action);
    std::fwrite(action, sizeof(std::int32_t), static_cast<std::size_t>(policy.action_width()), stdout);
  }
  return 0;
}
