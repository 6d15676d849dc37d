// Writes the policy loader's seed corpus: small valid policy files of every task, coder and action
// layout, into the folder given as the first argument.
#include <cstdio>
#include <string>
#include <vector>

#include "splkeeper/deploy/policy_writer.hpp"

namespace deploy = splkeeper::deploy;
namespace learn = splkeeper::learn;
namespace sim = splkeeper::sim;
namespace tasks = splkeeper::tasks;

namespace {

learn::ObservationEncoder encoder(const float* low, const float* high, int dims, bool rbf) {
  const std::vector<double> lo(low, low + dims), hi(high, high + dims);
  if (rbf) {
    learn::RbfConfig c;
    c.low = lo, c.high = hi, c.centres_per_dim.assign(static_cast<std::size_t>(dims), 2);
    return learn::ObservationEncoder(learn::RbfFeatures(c), learn::ObservationTransform(dims));
  }
  learn::TileCoderConfig c;
  c.low = lo, c.high = hi, c.tiles_per_dim.assign(static_cast<std::size_t>(dims), 1);
  c.num_tilings = 2;
  return learn::ObservationEncoder(learn::TileCoder(c), learn::ObservationTransform(dims));
}

void write(const std::string& path, const deploy::PolicyData& fields, const learn::ObservationEncoder& e,
           const std::vector<int>& actions) {
  std::size_t n = 0;
  for (int a : actions) n += e.coder().num_features() * static_cast<std::size_t>(a);
  std::vector<double> w(n);
  for (std::size_t i = 0; i < n; ++i) w[i] = static_cast<double>(i % 7) - 3.0;
  const std::vector<unsigned char> bytes = deploy::policy_file_bytes(deploy::owned_policy(fields, e, actions, w).data);
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr || std::fwrite(bytes.data(), 1, bytes.size(), f) != bytes.size()) std::perror(path.c_str());
  if (f != nullptr) std::fclose(f);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const std::string dir = argv[1];
  const deploy::PolicyData catching = deploy::catch_policy_fields(tasks::CatchTask(sim::SceneConfig{}, tasks::CatchConfig{}));
  tasks::PositionConfig c;
  c.velocity_levels = 2;
  const deploy::PolicyData positioning = deploy::position_policy_fields(tasks::PositionTask(sim::SceneConfig{}, c, false));
  const float* cl = tasks::kCatchObservationLow;
  const float* ch = tasks::kCatchObservationHigh;
  const float* pl = tasks::kPositionObservationLow;
  const float* ph = tasks::kPositionObservationHigh;
  write(dir + "/catch-tiles", catching, encoder(cl, ch, 4, false), {2});
  write(dir + "/catch-rbf", catching, encoder(cl, ch, 4, true), {2});
  write(dir + "/position-joint", positioning, encoder(pl, ph, 5, false), {8});
  write(dir + "/position-decentralized", positioning, encoder(pl, ph, 5, false), {2, 2, 2});
  return 0;
}
