// The learned joined keeper: two SARSA(lambda) learners with a switch between them, as
// hierarchical keepers do.
//
//   positioning  one learner per walk axis (the paper's decentralized positioning) over the
//                Keeper observation's five positioning values, learning from the paper's
//                positioning reward (equation 5, tasks::KeeperStepInfo::positioning) summed over
//                its own decision period (the Position task's 0.2 s RL step: its command is held
//                for `walk_hold` of the task's decisions, as a walking engine would hold it)
//   catching     one learner choosing the motion (none, genuflect, jump left, jump right) over
//                where and when the seen ball (its positions in the keeper's frame at this
//                decision and the one before) crosses the keeper's lateral axis, as B-Human's
//                keeper reasons: time to the crossing, lateral crossing point, ball speed
//                (catch_state below); it decides each decision from the kick on, while the
//                ball comes towards the keeper's axis, until it starts a motion, then learns from
//                the shot's outcome (the task's reward: +1 save, -1 goal, the cost of a needless
//                dive)
//
// The switch is the observation's `kicked` flag: before the kick there is nothing to catch (the
// task starts no motion then); from the kick on both learners act, the positioning learner
// still walking the keeper to the ball's line while the catching learner watches the shot.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "splkeeper/learn/observation_transform.hpp"
#include "splkeeper/learn/sarsa_lambda.hpp"
#include "splkeeper/tasks/keeper.hpp"

namespace splkeeper::agents {

// The catching learner's state: the seen ball's crossing of the keeper's lateral (y) axis at its
// velocity over the last decision, from the estimate's positions then and now (as the paper's
// catcher reads the ball's current and previous position: the ball model's own velocity lags a
// kick by a second under B-Human's process noise), in a straight line (the learner absorbs the
// rolling deceleration).
inline constexpr int kCatchStateSize = 3;
inline constexpr const char* kCatchStateNames[kCatchStateSize] = {"time_to_keeper_s", "crossing_y_mm", "ball_speed_mm_s"};
inline constexpr float kCatchStateLow[kCatchStateSize] = {0.f, -3000.f, 0.f};
inline constexpr float kCatchStateHigh[kCatchStateSize] = {3.f, 3000.f, 3000.f};

// The catching state of a Keeper observation and the seen ball's position (keeper frame, mm) one
// decision (`period_s`) before; a ball not coming towards the keeper's axis crosses it "never"
// (the time bound) where it is now.
inline void catch_state(const float* obs, const float previous[2], double period_s, float* state) {
  const float x = obs[tasks::kKeeperBallObservation], y = obs[tasks::kKeeperBallObservation + 1];
  const float vx = static_cast<float>((x - previous[0]) / period_s);
  const float vy = static_cast<float>((y - previous[1]) / period_s);
  const bool coming = vx < -1.f;  // mm/s
  const float t = coming ? std::max(0.f, x / -vx) : kCatchStateHigh[0];
  state[0] = std::min(t, kCatchStateHigh[0]);
  state[1] = std::clamp(coming ? y + vy * state[0] : y, kCatchStateLow[1], kCatchStateHigh[1]);
  state[2] = std::min(std::sqrt(vx * vx + vy * vy), kCatchStateHigh[2]);
}

class HierarchicalKeeperAgent {
 public:
  static constexpr bool kLearns = true;

  // `walk_coder` spans the five positioning values, `catch_coder` the catching state (kCatchState*).
  struct Walk {
    learn::FeatureCoder coder;
    learn::ObservationTransform transform;
    int velocity_levels = 5;
    int hold = 1;  // task decisions per positioning decision
    learn::SarsaConfig config;
  };
  HierarchicalKeeperAgent(Walk walk, learn::FeatureCoder catch_coder, learn::ObservationTransform catch_transform,
                          const learn::SarsaConfig& catch_config)
      : walk_encoder_(std::move(walk.coder), std::move(walk.transform)),
        walk_hold_(std::max(1, walk.hold)),
        walk_levels_(walk.velocity_levels),
        walk_(walk_encoder_.coder().num_features(), walk_encoder_.coder().max_active(),
              {walk.velocity_levels, walk.velocity_levels, walk.velocity_levels}, walk.config),
        catch_encoder_(std::move(catch_coder), std::move(catch_transform)),
        catch_(catch_encoder_.coder().num_features(), catch_encoder_.coder().max_active(), tasks::kKeeperNumMotions,
               catch_config) {}

  // The positioning learners explore with streams (seed, 6 stream + axis), the catching learner
  // with (seed, 6 stream + 3): disjoint, one agent per seed index.
  void seed(std::uint64_t seed, std::uint64_t stream) {
    walk_.reseed(seed, 2 * stream);  // DecentralizedSarsa: (2 stream) * 3 axes + axis
    catch_.reseed(seed, 6 * stream + 3);
  }

  void start(const tasks::KeeperTask& task, const float* obs, std::int32_t* action) {
    walk_.start(walk_encoder_.encode(obs), levels_);
    held_ = 0;
    walk_reward_ = 0.0;
    positioning_ = true;
    catching_ = committed_ = false;
    remember(obs);
    decide_motion(task, 0.0, obs);
    write(action);
  }
  void step(const tasks::KeeperTask& task, double reward, const float* obs, std::int32_t* action) {
    if (positioning_) {
      walk_reward_ += task.last_info().positioning.total;
      if (++held_ == walk_hold_) {
        walk_.step(walk_reward_, walk_encoder_.encode(obs), levels_);
        held_ = 0;
        walk_reward_ = 0.0;
      }
    }
    const bool was_positioning = positioning_;
    decide_motion(task, reward, obs);
    if (was_positioning && !positioning_) walk_.end(walk_reward_);  // the switch ends their episode
    write(action);
  }
  void end(const tasks::KeeperTask& task, double reward, bool terminated, const float* obs) {
    if (positioning_) {
      const double walk_reward = walk_reward_ + task.last_info().positioning.total;
      if (terminated) walk_.end(walk_reward);
      else walk_.truncate(walk_reward, walk_encoder_.encode(obs));
    }
    if (!catching_) return;  // no shot came this episode: nothing for the catching learner
    if (terminated) catch_.end(reward);
    else catch_.truncate(reward, catch_features(task, obs));
  }
  // Greedy: the positioning learners' levels until the shot comes, then the catching learner's
  // motion. The ball's previous position and the walk's hold restart with an episode (time zero).
  void act(const tasks::KeeperTask& task, const float* obs, std::int32_t* action) const {
    if (task.scene().time_s() == 0.0) {
      remember(obs);
      held_ = 0;
      positioning_ = true;
    }
    if (positioning_ && held_ == 0) walk_.act(walk_encoder_.encode(obs), levels_);
    held_ = (held_ + 1) % walk_hold_;
    motion_ = 0;
    if (may_start_motion(obs)) {
      const learn::SparseFeatures& phi = catch_features(task, obs);
      if (coming()) {
        motion_ = catch_.act(phi);
        stand_still();
      }
    }
    remember(obs);
    write(action);
  }
  // Weights: the three positioning learners in axis order, then the catching learner.
  std::size_t num_weights() const { return walk_weights() + catch_.q().num_weights(); }
  void get_weights(double* out) const {
    for (int i = 0; i < walk_.num_axes(); ++i) out = copy_out(walk_.axis(i), out);
    copy_out(catch_, out);
  }
  void set_weights(const double* in) {
    for (int i = 0; i < walk_.num_axes(); ++i) in = copy_in(walk_.axis(i), in);
    copy_in(catch_, in);
  }
  // Every learner's state between episodes, in the weights' order, for checkpoints.
  std::vector<learn::LearnerState> learner_states() const {
    std::vector<learn::LearnerState> out;
    for (int i = 0; i < walk_.num_axes(); ++i) out.push_back(walk_.axis(i).state());
    out.push_back(catch_.state());
    return out;
  }
  void set_learner_states(const learn::LearnerState* in) {
    for (int i = 0; i < walk_.num_axes(); ++i) walk_.axis(i).set_state(in[i]);
    catch_.set_state(in[walk_.num_axes()]);
  }

  const learn::DecentralizedSarsa& positioning() const { return walk_; }
  const learn::SarsaLambda& catching() const { return catch_; }

 private:
  // A motion can start once the striker has kicked while the keeper stands or walks.
  static bool may_start_motion(const float* obs) {
    return obs[tasks::kKeeperKickedObservation] > 0.5f && obs[tasks::kKeeperMotionObservation] < 0.5f;
  }

  // The catching learner's turn: its first decision at the first standing moment after the kick,
  // then one per decision until it starts a motion; after that it waits for the outcome.
  void decide_motion(const tasks::KeeperTask& task, double reward, const float* obs) {
    motion_ = 0;
    if (!committed_ && may_start_motion(obs)) {
      const learn::SparseFeatures& phi = catch_features(task, obs);
      if (coming()) {
        motion_ = catching_ ? catch_.step(reward, phi) : catch_.start(phi);
        catching_ = true;
        committed_ = motion_ != 0;
        stand_still();
      }
    }
    remember(obs);
  }
  // While the shot comes the keeper stops walking (B-Human's keeper stands to prepare a catch):
  // its own turning would move the ball's positions in its frame, which the catching state reads.
  void stand_still() const {
    positioning_ = false;
    for (int& level : levels_) level = walk_levels_ / 2;
  }
  // The catching learner decides only while the ball comes towards the keeper's axis: a dive at
  // a ball that does not is blind, and these states would teach it nothing.
  bool coming() const { return state_[0] < kCatchStateHigh[0]; }

  const learn::SparseFeatures& catch_features(const tasks::KeeperTask& task, const float* obs) const {
    catch_state(obs, previous_ball_, task.config().decision_period_s, state_);
    return catch_encoder_.encode(state_);
  }
  void remember(const float* obs) const {
    previous_ball_[0] = obs[tasks::kKeeperBallObservation];
    previous_ball_[1] = obs[tasks::kKeeperBallObservation + 1];
  }

  void write(std::int32_t* action) const {
    for (int i = 0; i < 3; ++i) action[i] = levels_[i];
    action[3] = motion_;
  }

  std::size_t walk_weights() const {
    std::size_t n = 0;
    for (int i = 0; i < walk_.num_axes(); ++i) n += walk_.axis(i).q().num_weights();
    return n;
  }
  static double* copy_out(const learn::SarsaLambda& learner, double* out) {
    const double* w = learner.weights();
    for (std::size_t k = 0; k < learner.q().num_weights(); ++k) *out++ = w[k];
    return out;
  }
  static const double* copy_in(learn::SarsaLambda& learner, const double* in) {
    double* w = learner.weights();
    for (std::size_t k = 0; k < learner.q().num_weights(); ++k) w[k] = *in++;
    return in;
  }

  learn::ObservationEncoder walk_encoder_;
  int walk_hold_ = 1;
  int walk_levels_ = 5;
  learn::DecentralizedSarsa walk_;
  learn::ObservationEncoder catch_encoder_;
  learn::SarsaLambda catch_;
  mutable int held_ = 0;      // task decisions the walk command has been held
  mutable bool positioning_ = true;  // the positioning learners walk the keeper (until the shot comes)
  double walk_reward_ = 0.0;  // the positioning reward over them
  bool catching_ = false;     // the catching learner's episode has begun (the ball was kicked)
  bool committed_ = false;  // ... and it has started a motion
  mutable int levels_[3] = {0, 0, 0};
  mutable int motion_ = 0;
  mutable float state_[kCatchStateSize] = {};
  mutable float previous_ball_[2] = {};  // the seen ball at the last decision, keeper frame, mm
};

}  // namespace splkeeper::agents
