// The CANopen master subset a CSP drive needs: NMT, SYNC, a heartbeat consumer, EMCY decoding and
// an expedited SDO client with timeouts and abort codes. It owns the per-node view (NMT state,
// last heartbeat, statusword, position, EMCY) that received frames update. Bring-up calls block
// on the transport's clock and throw CanError; cyclic calls are noexcept and allocation-free.
#pragma once

#include <array>
#include <bitset>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "rotrax/can/candump_log.hpp"
#include "rotrax/can/canopen.hpp"
#include "rotrax/can/transport.hpp"
#include "rotrax/hal/backend.hpp"

namespace rotrax::can {

// A bring-up failure with a message naming the node, the object and what to do.
class CanError : public hal::BackendError {
 public:
  using hal::BackendError::BackendError;
};

struct NodeStatus {
  std::uint8_t node = 0;
  canopen::NmtState nmt = canopen::NmtState::pre_operational;
  std::int64_t last_heartbeat_ns = std::numeric_limits<std::int64_t>::min();  // [ns] transport clock
  std::uint32_t boot_ups = 0;                                                 // boot-up messages seen
  std::uint16_t statusword = 0;
  std::int32_t position = 0;  // [counts] 0x6064
  std::int32_t velocity = 0;  // [counts/s] 0x606C
  bool has_status = false;    // a TPDO1 arrived at least once
  bool fresh = false;         // TPDO1 since the last take_fresh()
  std::int64_t stamp_ns = 0;  // [ns] transport clock, receive time of the last TPDO1
  std::uint32_t emcy_count = 0;
  canopen::Emcy last_emcy{};
};

struct MasterCounters {
  std::uint64_t tx_frames = 0;
  std::uint64_t rx_frames = 0;
  std::uint64_t tx_dropped = 0;        // sends that failed after the retries (ENOBUFS, EAGAIN, ...)
  std::uint64_t ignored_frames = 0;    // well-formed frames nobody here expects
  std::uint64_t malformed_frames = 0;  // an expected id with the wrong length or content
  std::uint64_t error_frames = 0;
  std::uint64_t unexpected_sdo = 0;  // SDO responses without a request outstanding
};

// Frames outside the CANopen ids the master handles (another profile's feedback): the master
// offers each one to a listener before counting it as ignored. `stamp_ns` is on the transport clock.
class FrameListener {
 public:
  enum class Take : std::uint8_t { not_mine, taken, malformed };
  virtual Take take(const Frame& f, std::int64_t stamp_ns) noexcept = 0;

 protected:
  ~FrameListener() = default;
};

class Master {
 public:
  // `nodes`: the configured node ids. `log` may be null. Both must outlive the master.
  Master(Transport& bus, std::span<const std::uint8_t> nodes, CandumpLog* log);

  // ---- cyclic ----
  // Sends one frame, retrying a full queue until `deadline_ns`; a failure is counted as dropped.
  std::error_code send(const Frame& f, std::int64_t deadline_ns) noexcept;
  // Takes every waiting frame (at most `max_frames`) and updates the node view. Also refreshes the
  // realtime - monotonic offset used for log and feedback stamps (it moves only with clock slews).
  void poll(std::size_t max_frames = 512) noexcept;
  [[nodiscard]] std::span<NodeStatus> nodes() noexcept { return nodes_; }
  [[nodiscard]] std::span<const NodeStatus> nodes() const noexcept { return nodes_; }
  [[nodiscard]] BusState bus_state() const noexcept { return bus_state_; }
  [[nodiscard]] const MasterCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] Transport& bus() noexcept { return bus_; }
  // Nodes heard on the bus (heartbeat, boot-up, EMCY or SDO), configured or not.
  [[nodiscard]] const std::bitset<128>& heard() const noexcept { return heard_; }
  // Offers every non-error frame to `listener` first (null: none). It must outlive the master.
  void listen(FrameListener* listener) noexcept { listener_ = listener; }

  // ---- bring-up (block on the transport clock, throw CanError) ----
  void nmt(canopen::NmtCommand command, std::uint8_t node);
  // Waits until every configured node has sent a boot-up message after `since_boot_ups`
  // (the counts at the NMT reset), at most timeout_s [s].
  void wait_boot_up(std::span<const std::uint32_t> since_boot_ups, double timeout_s);
  void sdo_write(std::uint8_t node, canopen::ObjectAddress at, std::uint32_t value, std::uint8_t size,
                 double timeout_s);
  [[nodiscard]] std::uint32_t sdo_read(std::uint8_t node, canopen::ObjectAddress at, double timeout_s);
  // "3, 4" for the nodes heard, "none" when nobody answered.
  [[nodiscard]] std::string heard_list() const;

 private:
  void dispatch(const Frame& f) noexcept;
  NodeStatus* find(std::uint8_t node) noexcept;
  canopen::SdoMessage sdo_transfer(const Frame& request, double timeout_s, const char* what);

  Transport& bus_;
  CandumpLog* log_;
  std::int64_t realtime_offset_ns_ = 0;  // bus_.realtime_offset_ns(), refreshed once per poll()
  std::vector<NodeStatus> nodes_;
  BusState bus_state_ = BusState::active;
  MasterCounters counters_;
  std::bitset<128> heard_;
  // The one SDO transfer outstanding (bring-up only).
  std::uint8_t sdo_node_ = 0;
  bool sdo_waiting_ = false;
  bool sdo_done_ = false;
  canopen::SdoMessage sdo_reply_{};
  FrameListener* listener_ = nullptr;
};

}  // namespace rotrax::can
