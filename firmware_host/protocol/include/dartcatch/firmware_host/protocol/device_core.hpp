#pragma once
// The device side of the protocol as a state machine with no I/O: the firmware's USB stack (or
// the FunctionFS emulator) hands it each vendor SETUP packet and OUT data stage, calls tick()
// with the device clock, and sends what take_records() gives it on the bulk IN endpoint.
//   idle --CONFIGURE--> configured --START--> running --STOP / count reached--> configured
//   any  --reset() (bus reset, unplug)--> idle
// Every refused request leaves its reason in the status reply (GET_STATUS), because an OUT
// request's data stage has been acknowledged before it can be checked.
// Fixed capacity, no allocation, no exceptions, no OS.
#include <array>
#include <cstddef>
#include <cstdint>

#include "dartcatch/firmware_host/protocol/messages.hpp"

namespace dartcatch::firmware_host::protocol {

struct DeviceIdentity {
  std::uint8_t protocol_version = kProtocolVersion;  // the emulator can claim another to test refusal
  std::uint8_t outputs = kMaxOutputs;
  std::uint32_t max_rate_hz = 10'000;
  std::uint32_t capabilities = kCapPing | kCapOverflowReport | kCapPerOutputWidth | kCapPulseCount;
  std::array<char, kFirmwareStringSize> firmware{};
};

struct SetupPacket {
  std::uint8_t request_type = 0;
  std::uint8_t request = 0;
  std::uint16_t value = 0;
  std::uint16_t index = 0;
  std::uint16_t length = 0;
};

enum class SetupAction : std::uint8_t {
  reply,      // send reply[0, reply_size) as the IN data stage
  read_data,  // read `length` bytes of OUT data, then call on_data()
  stall,      // refuse (STALL ep0); the reason is in the status reply
};

struct SetupResult {
  SetupAction action = SetupAction::stall;
  std::size_t reply_size = 0;
};

class DeviceCore {
 public:
  // Records waiting for the host: 1 s at 500 Hz. A full queue drops the newest pulse's record
  // (the pulse itself is made) and flags the next record with the count.
  static constexpr std::size_t kQueueCapacity = 512;

  explicit DeviceCore(const DeviceIdentity& identity);

  SetupResult on_setup(const SetupPacket& setup, std::int64_t device_now_ns, Out reply);
  void on_data(const SetupPacket& setup, In data, std::int64_t device_now_ns);
  // Makes every pulse due at or before device_now_ns (catching up after a late call).
  void tick(std::int64_t device_now_ns);
  // Encodes queued records into `out`, whole records only; returns the bytes written.
  std::size_t take_records(Out out);
  // Device time of the next pulse; -1 when not running.
  std::int64_t next_pulse_ns() const { return state_ == DeviceState::running ? next_pulse_ns_ : -1; }
  std::size_t queued() const { return queued_; }
  void reset();

  DeviceState state() const { return state_; }
  const StatusReply& status() const { return status_; }
  const Configure& configuration() const { return config_; }

 private:
  void finish_command(std::uint8_t request, ProtocolError result);
  ProtocolError apply_configure(In data);
  ProtocolError apply_start(In data, std::int64_t device_now_ns);
  ProtocolError apply_stop(In data);
  void push(const EventRecord& record);

  DeviceIdentity identity_;
  DeviceState state_ = DeviceState::idle;
  Configure config_{};
  StatusReply status_{};
  std::int64_t next_pulse_ns_ = 0;
  std::uint16_t pending_dropped_ = 0;
  std::array<EventRecord, kQueueCapacity> queue_{};
  std::size_t head_ = 0;
  std::size_t queued_ = 0;
};

}  // namespace dartcatch::firmware_host::protocol
