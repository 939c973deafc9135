// Random frames into every decoder: no crash, and each frame is either rejected with a message
// naming the identifier or accepted — and an accepted frame encodes back to the same bytes
// (so nothing was read that the encoder would not have written).
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "dartcatch/drivers/can/e2e.hpp"
#include "dartcatch/drivers/can/protocol.hpp"

namespace {

using namespace dartcatch::can;

const ProtocolIds kIds;

CanFrame random_frame(std::mt19937_64& rng, bool valid_crc) {
  static constexpr std::uint8_t kFdLengths[] = {0, 1, 7, 8, 12, 16, 20, 24, 32, 48, 64};
  CanFrame f;
  const std::uint32_t ids[] = {kIds.setpoint, kIds.heartbeat, kIds.robot_status, kIds.sim_clock,
                               static_cast<std::uint32_t>(rng() & kMaxStandardId)};
  f.id = ids[rng() % 5];
  f.fd = rng() % 4 == 0;
  if (f.fd) {
    f.len = kFdLengths[rng() % std::size(kFdLengths)];
  } else {
    // Mostly the right length, so the field checks behind the length check are reached.
    f.len = rng() % 4 == 0 ? static_cast<std::uint8_t>(rng() % 9) : 8;
  }
  for (auto& b : f.data) b = static_cast<std::uint8_t>(rng());
  if (valid_crc && f.len > 0) f.data[0] = e2e_crc8(f.id, {f.data.data() + 1, f.len - 1U});
  return f;
}

bool same_payload(const CanFrame& a, const CanFrame& b) {
  return a.id == b.id && a.len == b.len && a.fd == b.fd && std::memcmp(a.data.data(), b.data.data(), a.len) == 0;
}

template <class Decode, class Encode>
void fuzz(const char* what, std::uint32_t id, Decode decode, Encode encode, int* accepted, int* rejected) {
  std::mt19937_64 rng(0xDA27CA7C ^ id);
  for (int i = 0; i < 40000; ++i) {
    const CanFrame f = random_frame(rng, i % 2 == 0);
    const auto out = decode(f, id);
    if (out) {
      ++*accepted;
      const CanFrame again = encode(*out, id, f);
      EXPECT_TRUE(same_payload(f, again)) << what << ": accepted frame " << i << " does not re-encode to itself";
    } else {
      ++*rejected;
      const std::string message = describe(out.error());
      char hex[8];
      std::snprintf(hex, sizeof hex, "0x%03X", static_cast<unsigned>(f.id));
      EXPECT_NE(message.find(hex), std::string::npos) << what << ": " << message;
    }
  }
}

TEST(CanFuzz, SetpointDecoder) {
  int accepted = 0, rejected = 0;
  fuzz("setpoint", kIds.setpoint, [](const CanFrame& f, std::uint32_t id) { return decode_setpoint(f, id); },
       [](const SetpointFields& s, std::uint32_t id, const CanFrame& f) {
         CanFrame e = encode_setpoint(s, id, f.fd);
         return e;
       },
       &accepted, &rejected);
  EXPECT_GT(accepted, 1000);  // the valid-CRC half reaches the field checks
  EXPECT_GT(rejected, 1000);
}

TEST(CanFuzz, HeartbeatDecoder) {
  int accepted = 0, rejected = 0;
  fuzz("heartbeat", kIds.heartbeat, [](const CanFrame& f, std::uint32_t id) { return decode_heartbeat(f, id); },
       [](const HeartbeatFields& h, std::uint32_t id, const CanFrame&) { return encode_heartbeat(h, id); }, &accepted,
       &rejected);
  EXPECT_GT(accepted, 100);
  EXPECT_GT(rejected, 1000);
}

TEST(CanFuzz, RobotStatusDecoder) {
  int accepted = 0, rejected = 0;
  fuzz("robot status", kIds.robot_status,
       [](const CanFrame& f, std::uint32_t id) { return decode_robot_status(f, id); },
       [](const RobotStatusFields& r, std::uint32_t id, const CanFrame&) { return encode_robot_status(r, id); },
       &accepted, &rejected);
  EXPECT_GT(accepted, 100);
  EXPECT_GT(rejected, 1000);
}

TEST(CanFuzz, SimClockDecoder) {
  int accepted = 0, rejected = 0;
  fuzz("sim clock", kIds.sim_clock, [](const CanFrame& f, std::uint32_t id) { return decode_sim_clock(f, id); },
       [](const SimClockFields& s, std::uint32_t id, const CanFrame&) { return encode_sim_clock(s, id); }, &accepted,
       &rejected);
  EXPECT_GT(accepted, 100);
  EXPECT_GT(rejected, 1000);
}

}  // namespace
