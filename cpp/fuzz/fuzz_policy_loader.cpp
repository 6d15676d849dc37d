// libFuzzer target for the robot-side runtime's loader (deploy/policy.hpp): any bytes either load
// or are refused with a status and a field, never crash, leak or trip a sanitizer; a loaded policy
// decides on an observation made of the input's first bytes.
//
//   clang++ -std=c++17 -g -O1 -fsanitize=fuzzer,address,undefined -I cpp/include \
//       cpp/fuzz/fuzz_policy_loader.cpp -o fuzz_policy_loader
//   ./fuzz_policy_loader -max_total_time=60 cpp/fuzz/corpus/policy_loader
//
// The seed corpus holds small valid files (cpp/fuzz/make_corpus.cpp); because every file carries a
// CRC-32, mutated inputs mostly stop at the checksum, so the target also re-seals each input
// with a correct CRC and length to reach the field checks.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include "splkeeper/deploy/policy.hpp"

namespace deploy = splkeeper::deploy;

namespace {

void try_load(const unsigned char* data, std::size_t size) {
  deploy::Policy policy;
  const deploy::Status status = policy.load(data, size);
  if ((status == deploy::Status::kOk) != policy.loaded()) __builtin_trap();
  if (status != deploy::Status::kOk) {
    if (policy.error_field()[0] == '\0' || policy.error_message()[0] == '\0') __builtin_trap();
    return;
  }
  float obs[8] = {};
  const std::size_t n = policy.data().observation_size;
  for (std::size_t i = 0; i < n && i < 8; ++i) obs[i] = 20.0f * static_cast<float>(data[i % size]);
  std::int32_t action[deploy::kMaxLearners] = {};
  policy.decide(obs, action);
  for (int i = 0; i < policy.action_width(); ++i)
    if (action[i] < 0 || static_cast<std::uint32_t>(action[i]) >= policy.data().num_actions[i]) __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try_load(data, size);
  if (size < deploy::kPolicyPrefixBytes + 4 || size > (1u << 20)) return 0;
  // The same bytes with a correct length field and CRC-32, so that mutations reach the fields.
  std::vector<unsigned char> sealed(data, data + size);
  std::memcpy(sealed.data(), deploy::kPolicyMagic, sizeof deploy::kPolicyMagic);
  for (int i = 0; i < 4; ++i) sealed[8 + i] = static_cast<unsigned char>(deploy::kPolicyFormatVersion >> (8 * i));
  for (int i = 0; i < 8; ++i) sealed[12 + i] = static_cast<unsigned char>(static_cast<std::uint64_t>(size) >> (8 * i));
  const std::uint32_t crc = deploy::crc32(sealed.data(), size - 4);
  for (int i = 0; i < 4; ++i) sealed[size - 4 + i] = static_cast<unsigned char>(crc >> (8 * i));
  try_load(sealed.data(), sealed.size());
  return 0;
}
