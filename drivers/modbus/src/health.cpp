// The Modbus backend's feedback health: decoding the feedback block and the checks on it (device
// fault, stalled sequence echo, frozen positions while off target), and the fault text, formatted
// only when asked (last_error() is not real-time; read()/write() only record what happened).
#include <cmath>
#include <cstdio>

#include "backend_private.hpp"
#include "rotrax/modbus/errors.hpp"

namespace rotrax::modbus {

hal::Status ModbusBackend::absorb_feedback() noexcept {
  const std::size_t n = codec_->axis_count();
  state_ = codec_->decode({rx_.data(), codec_->feedback_block().count});
  if (wrote_since_read_) {  // count reads that follow a new command only
    stall_count_ = state_.echo == last_echo_ ? stall_count_ + 1 : 0;
    if (stall_count_ == cfg_.stall_cycles) ++counts_.stalls;
    wrote_since_read_ = false;
  }
  last_echo_ = state_.echo;
  bool still = true;
  bool off_target = false;
  for (std::size_t i = 0; i < n; ++i) {
    still = still && state_.position[i] == prev_position_[i];
    off_target = off_target || std::abs(cmd_.position[i] - state_.position[i]) > cfg_.frozen_tolerance;
    prev_position_[i] = state_.position[i];
  }
  // By time, not by reads: a device refreshes its feedback at its own rate, slower than a fast loop.
  bool frozen = false;
  if (mode_ == Mode::following && still && off_target) {
    if (frozen_since_ns_ == 0) frozen_since_ns_ = rx_stamp_ns_;
    const double spell_s = static_cast<double>(rx_stamp_ns_ - frozen_since_ns_) * 1e-9;
    frozen = cfg_.frozen_time_s > 0.0 && spell_s >= cfg_.frozen_time_s;
    if (frozen && !frozen_reported_) ++counts_.frozen;
    frozen_reported_ = frozen;
  } else {
    frozen_since_ns_ = 0;
    frozen_reported_ = false;
  }

  if ((state_.statusword & kStatusFault) != 0) {
    error_ = {hal::Status::device_fault, 0, state_.error_code, "device fault"};
    return hal::Status::device_fault;
  }
  if (cfg_.stall_cycles > 0 && stall_count_ >= cfg_.stall_cycles) {
    error_ = {hal::Status::device_fault, 0, kFaultStalledEcho, "stalled echo"};
    return hal::Status::device_fault;
  }
  if (frozen) {
    error_ = {hal::Status::device_fault, 0, kFaultFrozenFeedback, "frozen feedback"};
    return hal::Status::device_fault;
  }
  return hal::Status::ok;
}

std::string ModbusBackend::last_error() const {
  if (error_.status == hal::Status::ok) return {};
  std::string what = std::string(error_.op) + ": ";
  if (error_.errnum != 0) return what + describe_error(error_.errnum);
  switch (error_.fault) {
    case kFaultStalledEcho:
      return what + "the device stopped echoing the command sequence (echo " + std::to_string(state_.echo) + " for " +
             std::to_string(stall_count_) + " reads, last sent " + std::to_string(seq_) + ")";
    case kFaultFrozenFeedback:
      return what + "the position feedback stopped changing for " +
             std::to_string(static_cast<long long>(static_cast<double>(rx_stamp_ns_ - frozen_since_ns_) * 1e-6)) +
             " ms while off target";
    case kFaultSaturated: return what + "a target does not fit the int32 register (check scale)";
    default: break;
  }
  if (error_.status == hal::Status::device_fault) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "statusword 0x%04X, error code 0x%04X%s", state_.statusword, state_.error_code,
                  state_.error_code == kErrorWatchdog  ? " (watchdog expired)"
                  : state_.error_code == kErrorBadMode ? " (unsupported mode)"
                                                       : "");
    return what + buf;
  }
  return std::string(error_.op);
}

}  // namespace rotrax::modbus
