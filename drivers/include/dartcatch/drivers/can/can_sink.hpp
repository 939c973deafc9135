#pragma once
// Setpoints onto the CAN bus. offer() runs on the tracker's real-time thread: it encodes the
// setpoint and hands it to the socket without blocking (MSG_DONTWAIT). When the interface's
// queue is full (ENOBUFS) the setpoint is held — one only: a newer setpoint replaces it, never
// queues behind it — and the sink's own service thread retries it every resend period.
//
// The service thread ("dc-can") also sends the heartbeat, receives the robot's status through
// the socket's filter, reads transmit timestamps (trigger -> CAN TX latency), watches error
// frames (bus-off, error-passive, restart), and reopens the channel when the interface
// disappears or was missing at start. offer() never allocates, throws or sleeps; the only
// thing the two threads share for sending is a try-flag: whoever holds it sends, the other
// leaves its setpoint in the mailbox for the holder.
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "dartcatch/drivers/can/can_port.hpp"
#include "dartcatch/drivers/can/e2e.hpp"
#include "dartcatch/drivers/can/protocol.hpp"
#include "dartcatch/drivers/error.hpp"
#include "dartcatch/drivers/setpoint/setpoint_sink.hpp"

namespace dartcatch::can {

struct CanSinkConfig {
  std::string interface = "can0";
  ProtocolIds ids;
  bool fd = false;                                 // setpoints as 16-byte CAN FD frames
  std::int64_t heartbeat_period_ns = 100'000'000;  // 10 Hz
  std::int64_t robot_timeout_ns = 500'000'000;     // robot status older than this: "robot silent"
  std::int64_t reopen_period_ns = 1'000'000'000;   // retry a missing interface this often
  std::int64_t resend_period_ns = 1'000'000;       // retry a setpoint the full queue refused
  int send_buffer_bytes = 0;                       // SO_SNDBUF; 0: the kernel's default
  std::size_t latency_samples = 1 << 16;           // trigger -> TX stamps kept (the first ones)
  // The simulated cell's scene clock for the robot simulator (protocol.hpp SimClockFields).
  bool sim_clock = false;
  std::int64_t sim_epoch_ns = 0;
  std::uint64_t sim_seed = 0;
  std::int64_t sim_clock_period_ns = 250'000'000;
  // Runs first on the service thread (the caller's chance to name and place it).
  std::function<void()> on_thread_start;
};

struct CanSinkStats {
  std::uint64_t sent = 0;              // setpoint frames the interface accepted
  std::uint64_t queue_full = 0;        // sends refused with a full queue (the setpoint was held)
  std::uint64_t expired = 0;           // held setpoints dropped because their impact had passed
  std::uint64_t link_errors = 0;       // sends refused: link down, interface gone, other errors
  std::uint64_t open_failures = 0;     // attempts to open the channel that failed
  std::uint64_t reopened = 0;          // the channel was opened again after losing it
  std::uint64_t error_frames = 0;
  std::uint64_t bus_off_events = 0;
  std::uint64_t restarts = 0;          // controller restarted after bus-off
  std::uint64_t heartbeats_sent = 0;
  std::uint64_t sim_clocks_sent = 0;
  std::uint64_t robot_status_received = 0;
  std::uint64_t robot_status_rejected = 0;  // bad length, CRC or field
  std::uint64_t robot_counter_skips = 0;    // robot status messages missing per the alive counter
  std::uint64_t tx_stamps = 0;              // setpoint frames with a transmit timestamp
  std::uint64_t tx_stamps_unmatched = 0;    // setpoint stamps whose frame was no longer on record
  // Of the matched ones, with a hardware stamp too (the adapter's clock, not comparable with
  // the host's: counted, not used for the latency, which is software stamp - trigger).
  std::uint64_t tx_hardware_stamps = 0;
  bool connected = false;                   // a channel is open
  std::uint8_t faults = 0;                  // fault:: bits as in the latest heartbeat
};

struct RobotStatusSnapshot {
  bool valid = false;
  RobotStatusFields fields;
  std::int64_t received_ns = 0;
};

// Opens the channel; the default opens a SocketCanPort for the configuration.
using CanPortOpener = std::function<Result<std::unique_ptr<CanPort>>()>;

class CanSink final : public setpoint::SetpointSink {
 public:
  explicit CanSink(CanSinkConfig config, CanPortOpener opener = {});
  ~CanSink() override;  // stops
  CanSink(const CanSink&) = delete;
  CanSink& operator=(const CanSink&) = delete;

  // Opens the channel and starts the service thread. A channel that cannot be opened is not
  // fatal: the message is returned (to show at start) and the thread retries every
  // reopen_period. Fails only if the thread cannot be started.
  Result<std::optional<std::string>> start();
  void stop() noexcept;  // idempotent

  void offer(const setpoint::Setpoint& setpoint) noexcept override;
  setpoint::SinkCounters counters() const noexcept override;
  // Each setpoint frame's matched transmit stamp goes to the listener from the service thread,
  // and the counts after every service round (and once more when the thread ends).
  bool set_transmit_listener(setpoint::TransmitListener* listener) noexcept override;

  CanSinkStats stats() const;
  RobotStatusSnapshot robot_status() const;
  // Frame trigger -> software TX timestamp of the frame carrying its setpoint, ns, in order.
  std::vector<std::int64_t> trigger_to_tx_ns() const;
  // The most recent problem (open failure, rejected robot frame, send error), "" if none.
  std::string last_problem() const;

 private:
  void run() noexcept;
  void drain_locked() noexcept;
  void try_drain() noexcept;
  void lock_tx() noexcept;
  void unlock_tx() noexcept;
  bool open_port();
  void handle_received(const Received& r);
  void handle_stamp(const TxStamp& s);
  void send_heartbeat_locked(std::int64_t now);
  void send_sim_clock_locked(std::int64_t now);
  void remember_sent(const CanFrame& frame, const setpoint::Setpoint& setpoint) noexcept;
  void report_counts() noexcept;
  void note_problem(std::string text);
  std::uint8_t current_faults(std::int64_t now) const noexcept;

  CanSinkConfig config_;
  CanPortOpener opener_;
  setpoint::InProcessSink mailbox_;
  std::atomic<bool> busy_{false};
  std::atomic<bool> kick_{false};  // a setpoint was offered that the flag's holder must send
  // Owned by whoever holds busy_:
  std::unique_ptr<CanPort> port_;
  std::optional<setpoint::Setpoint> held_;
  std::uint8_t setpoint_counter_ = 0;
  std::uint8_t heartbeat_counter_ = 0, sim_clock_counter_ = 0;

  // Frames sent, for matching transmit timestamps (written under busy_, read by the service
  // thread): key = id, CRC byte and counter byte; a seqlock per slot. The key repeats (a 4-bit
  // counter, an 8-bit CRC), so a stamp matches the oldest record with its key sent after the
  // last one matched: stamps come in the order the frames were sent.
  struct SentRecord {
    std::atomic<std::uint64_t> key{0};
    std::atomic<std::uint64_t> order{0};  // 1 + its place in the send order
    std::atomic<std::int64_t> trigger_ns{0}, trigger_sequence{0}, handed_ns{0};
    std::atomic<std::uint32_t> setpoint_sequence{0};
  };
  static constexpr std::size_t kSentRecords = 32;
  SentRecord sent_records_[kSentRecords];
  std::atomic<std::size_t> sent_next_{0};

  std::atomic<std::uint64_t> replaced_held_{0}, failed_{0};
  std::atomic<std::uint64_t> sent_{0}, queue_full_{0}, expired_{0}, link_errors_{0};
  std::atomic<std::uint64_t> replaced_since_heartbeat_{0};
  std::atomic<bool> link_down_{false};
  std::atomic<bool> lost_device_{false};  // the interface is gone: the service thread reopens
  std::atomic<bool> ever_sent_{false};
  std::atomic<std::int64_t> last_offer_ns_{0};

  // Service thread only (read under mutex_ for snapshots):
  mutable std::mutex mutex_;
  CanSinkStats stats_;
  RobotStatusSnapshot robot_;
  std::string last_problem_;
  std::vector<std::int64_t> latencies_;
  std::uint64_t last_matched_order_ = 0;
  // Held by the service thread while it calls the listener, and by set_transmit_listener().
  std::mutex listener_mutex_;
  setpoint::TransmitListener* listener_ = nullptr;
  bool bus_off_ = false, error_passive_ = false;
  AliveCounterCheck robot_counter_;

  std::atomic<bool> stop_requested_{false};
  bool started_ = false;
  std::thread thread_;
};

}  // namespace dartcatch::can
