// Plain structs mirroring the fields of B-Human's representations that a keeper behaviour reads
// and writes (BallModel, RobotPose, FrameInfo, MotionRequest; names as in B-Human's code release,
// types reduced to plain floats). A team maps its own representations onto these in a few lines.
#pragma once

#include <cstdint>

namespace bhuman_style {

struct Vector2f {
  float x = 0.f;
  float y = 0.f;
};

// A pose: rotation (rad, counter-clockwise) and translation (mm).
struct Pose2f {
  float rotation = 0.f;
  Vector2f translation;
};

// BallState: the ball relative to the robot (robot frame: x forward, y left).
struct BallState {
  Vector2f position;  // mm
  Vector2f velocity;  // mm/s
  float radius = 50.f;  // mm
};

// BallModel: the filtered ball, relative to the robot.
struct BallModel {
  Vector2f lastPerception;            // the last percept relative to the robot, mm
  BallState estimate;                 // the filter's estimate
  std::uint32_t timeWhenLastSeen = 0;  // ms
  std::uint32_t timeWhenDisappeared = 0;  // ms
  std::uint8_t seenPercentage = 0;
};

// RobotPose: the robot in the field frame (origin at the centre, x towards the opponent goal).
struct RobotPose : Pose2f {
  float quality = 1.f;  // 0..1
};

// FrameInfo: the time of the current cognition frame.
struct FrameInfo {
  std::uint32_t time = 0;  // ms
};

// MotionRequest: what the motion side executes.
struct MotionRequest {
  enum Motion { stand, walk, keyframeMotion };
  enum KeyframeMotion { none, genuflect };
  Motion motion = stand;
  Pose2f walkSpeed;  // rotation rad/s, translation mm/s (robot frame)
  KeyframeMotion keyframeMotionRequest = none;  // which keyframe motion, with motion = keyframeMotion
};

}  // namespace bhuman_style
