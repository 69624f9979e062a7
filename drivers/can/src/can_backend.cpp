// The CAN backend's lifecycle and cycle: construction (validate), configure (bus load, filters,
// transport, log), activate, read, write, stop, deactivate, counters. The CiA 402 sequences are in
// can_cia402_sequence.cpp, faults and their text in can_faults.cpp, the config in can_config.cpp.
#include "rotrax/can/can_backend.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "can_backend_detail.hpp"
#include "can_profile.hpp"

namespace rotrax::can {
namespace {
using namespace canopen;
using detail::fmt;
using detail::to_ns;
}  // namespace

std::unique_ptr<Transport> open_socketcan(const std::string& interface, std::span<const RxFilter> filters) {
  try {
    auto s = std::make_unique<SocketCan>(SocketCan::open(interface));
    if (const std::error_code ec = s->set_filters(filters)) {
      throw CanError("CAN interface '" + interface + "': cannot set receive filters: " + ec.message());
    }
    return s;
  } catch (const std::system_error& e) {
    throw CanError(e.what());
  }
}

CanBackend::CanBackend(CanConfig config, TransportFactory open) : config_(std::move(config)), open_(std::move(open)) {
  can::validate(config_);
  // The one place the profile is chosen.
  profile_ = config_.profile == CanProfile::cia402 ? make_cia402_profile(*this) : make_raw_profile(*this);
}

CanBackend::~CanBackend() { deactivate(); }

bool CanBackend::accepts(hal::CommandKind kind) const noexcept {
  return kind == hal::CommandKind::joints || kind == hal::CommandKind::euler;
}

void CanBackend::validate(const hal::BackendSetup& setup) const {
  if (!accepts(setup.stream)) {
    throw CanError("CAN backend streams joints or euler angles, not " + std::string(hal::to_string(setup.stream)));
  }
  if (!(setup.period_s > 0.0)) throw CanError("CAN backend: control period must be > 0");
  if (setup.axis_names.size() != config_.joints.size()) {
    throw CanError("CAN backend: the job has " + std::to_string(setup.axis_names.size()) + " axes but the backend " +
                   std::to_string(config_.joints.size()) + " joints");
  }
  for (const std::string& axis : setup.axis_names) {
    const auto it =
        std::find_if(config_.joints.begin(), config_.joints.end(), [&](const CanJoint& j) { return j.name == axis; });
    if (it == config_.joints.end()) {
      std::string known;
      for (const CanJoint& j : config_.joints) known += (known.empty() ? "'" : ", '") + j.name + "'";
      throw CanError("CAN backend: no joint named '" + axis + "' (the backend has " + known + ")");
    }
  }
  if (config_.profile == CanProfile::cia402 && !interpolation_period(setup.period_s)) {
    throw CanError("CAN backend: the period " + fmt("%g", setup.period_s) +
                   " s cannot be written to 0x60C2 (mantissa 1..255 x 10^-6..10^0 s)");
  }
  const BusLoad load = estimate_bus_load(profile_->streams(1.0 / setup.period_s), config_.bitrate);
  if (load.fraction > config_.bus_load_ceiling) {
    throw CanError("CAN backend: estimated bus load " + fmt("%.1f", load.fraction * 100.0) + " % exceeds the ceiling " +
                   fmt("%.1f", config_.bus_load_ceiling * 100.0) + " %: " + fmt("%.0f", load.bits_per_s) +
                   " bit/s of " + fmt("%.0f", config_.bitrate) + " bit/s (" + load.breakdown +
                   ", worst-case bit stuffing); lower the rate, raise the bitrate or use fewer frames");
  }
}

void CanBackend::configure(const hal::BackendSetup& setup) {
  deactivate();
  validate(setup);
  drives_.clear();
  node_ids_.clear();
  for (std::size_t a = 0; a < setup.axis_names.size(); ++a) {
    const auto it = std::find_if(config_.joints.begin(), config_.joints.end(),
                                 [&](const CanJoint& j) { return j.name == setup.axis_names[a]; });
    Drive d;
    d.joint = &*it;
    d.axis = a;
    drives_.push_back(d);
    node_ids_.push_back(it->node);
  }
  profile_->configure(setup);
  load_ = estimate_bus_load(profile_->streams(1.0 / setup.period_s), config_.bitrate);  // validate() checked it
  setup_ = setup;
  period_ns_ = to_ns(setup.period_s);

  const std::vector<RxFilter> filters = profile_->filters();
  master_.reset();
  bus_.reset();
  log_.reset();
  const std::string& log_path = config_.log_path;
  if (!log_path.empty()) {
    try {
      log_ = std::make_unique<CandumpLog>(log_path, config_.interface);
    } catch (const std::system_error& e) {
      throw CanError(e.what());
    }
  }
  bus_ = open_(config_.interface, filters);
  if (!bus_) throw CanError("CAN interface '" + config_.interface + "' could not be opened");
  master_ = std::make_unique<Master>(*bus_, node_ids_, log_.get());
  profile_->attach(*master_);
  configured_ = true;
}

void CanBackend::activate() {
  if (!configured_) throw CanError("CAN backend: activate() before configure()");
  if (active_) return;
  fault_ = CanFault::none;
  fault_code_ = 0;
  fault_drive_ = 0;
  fault_detail_ = 0;
  dropped_note_ = 0;
  stopped_ = false;
  dropped_in_a_row_ = 0;
  try {
    profile_->bring_up();
  } catch (...) {
    shutdown_drives();
    if (log_) log_->flush();
    throw;
  }
  active_ = true;
}

hal::Status CanBackend::read(const hal::CycleTime& /*time*/, hal::Feedback& out) noexcept {
  if (!active_) return hal::Status::not_active;
  Master& m = *master_;
  m.poll();
  check_faults();
  out.axis_count = static_cast<std::uint8_t>(drives_.size());
  const bool fresh = profile_->read(out);
  out.fault_code = fault_code_;
  switch (fault_) {
    case CanFault::none: break;
    case CanFault::heartbeat_lost:
    case CanFault::bus_off:
    case CanFault::link_down: return hal::Status::disconnected;
    default: return hal::Status::device_fault;
  }
  return fresh ? hal::Status::ok : hal::Status::no_data;
}

hal::Status CanBackend::write(const hal::CycleTime& /*time*/, const Setpoint& sp) noexcept {
  if (!active_) return hal::Status::not_active;
  ++cycles_;
  const std::int64_t deadline =
      bus_->now_ns() + static_cast<std::int64_t>(config_.send_budget * static_cast<double>(period_ns_));
  const bool euler = setup_.stream == hal::CommandKind::euler;
  const std::uint64_t dropped_before = master_->counters().tx_dropped;
  if (const hal::Status s = profile_->write(sp, euler, deadline); s != hal::Status::ok) return s;
  if (master_->counters().tx_dropped == dropped_before) {
    dropped_in_a_row_ = 0;
    return hal::Status::ok;
  }
  // Dropped, not queued: the next cycle sends fresh targets. A few such cycles are tolerated.
  ++dropped_cycles_;
  if (master_->bus_state() == BusState::bus_off) latch(CanFault::bus_off, 0, 0);
  if (fault_ == CanFault::bus_off) return hal::Status::disconnected;
  if (++dropped_in_a_row_ < config_.max_dropped_cycles) return hal::Status::ok;
  if (fault_ == CanFault::none) dropped_note_ = dropped_in_a_row_;  // text in last_error()
  return hal::Status::comm_error;
}

void CanBackend::stop() noexcept {
  if (!active_ || stopped_) return;
  stopped_ = true;
  profile_->stop();
}

void CanBackend::shutdown_drives() noexcept {
  if (master_) profile_->shutdown();
}

void CanBackend::deactivate() noexcept {
  if (!active_) return;
  stop();
  shutdown_drives();
  if (log_) log_->flush();
  active_ = false;
}

std::vector<std::pair<std::string, double>> CanBackend::counters() const {
  std::vector<std::pair<std::string, double>> c;
  c.emplace_back("can_bus_load_percent", load_.fraction * 100.0);
  c.emplace_back("can_cycles", static_cast<double>(cycles_));
  c.emplace_back("can_dropped_cycles", static_cast<double>(dropped_cycles_));
  c.emplace_back("can_quick_stop_cycles", static_cast<double>(quick_stop_cycles_));
  c.emplace_back("can_quick_stop_unconfirmed", static_cast<double>(quick_stop_unconfirmed_));
  if (master_) {
    const MasterCounters& m = master_->counters();
    c.emplace_back("can_tx_frames", static_cast<double>(m.tx_frames));
    c.emplace_back("can_rx_frames", static_cast<double>(m.rx_frames));
    c.emplace_back("can_tx_dropped", static_cast<double>(m.tx_dropped));
    c.emplace_back("can_rx_overflows", static_cast<double>(bus_->rx_overflows()));
    c.emplace_back("can_ignored_frames", static_cast<double>(m.ignored_frames));
    c.emplace_back("can_malformed_frames", static_cast<double>(m.malformed_frames));
    c.emplace_back("can_error_frames", static_cast<double>(m.error_frames));
    c.emplace_back("can_unexpected_sdo", static_cast<double>(m.unexpected_sdo));
    c.emplace_back("can_bus_state", static_cast<double>(master_->bus_state()));
  }
  if (log_) {
    c.emplace_back("can_log_frames", static_cast<double>(log_->queued()));
    c.emplace_back("can_log_dropped", static_cast<double>(log_->dropped()));
    c.emplace_back("can_log_write_errors", static_cast<double>(log_->write_errors()));
  }
  c.emplace_back("can_fault", static_cast<double>(fault_));
  return c;
}

}  // namespace rotrax::can
