// Private to the CAN backend: what differs between its profiles, as one small interface. The
// backend (can_backend.cpp) owns the lifecycle, the bus, the master, the log, the counters and the
// fault latch; a profile owns what goes on the wire and what comes back: CiA 402 drives
// (can_cia402_profile.cpp) or plain command / feedback frames (can_raw_profile.cpp). The profile
// classes are nested in CanBackend, so they reach its state through `b_`.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "rotrax/can/can_backend.hpp"

namespace rotrax::can {

class CanBackend::Profile {
 public:
  explicit Profile(CanBackend& b) noexcept : b_(b) {}
  Profile(const Profile&) = delete;
  Profile& operator=(const Profile&) = delete;
  virtual ~Profile() = default;

  // configure(), after the drives are matched to the axes: checks what the profile needs of the
  // setup and orders the drives as its frames do; throws CanError.
  virtual void configure(const hal::BackendSetup& setup) = 0;
  // The frames per second at `rate_hz` control cycles, for the bus-load estimate.
  [[nodiscard]] virtual std::vector<FrameStream> streams(double rate_hz) const = 0;
  // The ids to receive.
  [[nodiscard]] virtual std::vector<RxFilter> filters() const = 0;
  // The master exists (end of configure()).
  virtual void attach(Master& /*master*/) noexcept {}
  // "node 3 (joint 'pan')" / "joint 'pan'", for bring-up errors.
  [[nodiscard]] virtual std::string drive_name(std::size_t i) const = 0;
  // activate(): until the devices follow; throws CanError (the backend then calls shutdown()).
  virtual void bring_up() = 0;
  // read(), after the master polled: latches what the profile can see (the backend checks bus-off).
  virtual void check_faults() noexcept = 0;
  // read(): positions and velocities of every axis, out.fresh and out.stamp_ns; returns out.fresh.
  virtual bool read(hal::Feedback& out) noexcept = 0;
  // write(): the frames of one cycle, each retried until `deadline_ns`; ok or device_fault.
  [[nodiscard]] virtual hal::Status write(const Setpoint& sp, bool euler, std::int64_t deadline_ns) noexcept = 0;
  // stop(): hold (stopped_ is already set).
  virtual void stop() noexcept = 0;
  // deactivate() and a failed activate(): leave the devices safe.
  virtual void shutdown() noexcept = 0;

 protected:
  CanBackend& b_;
};

class CanBackend::Cia402Profile final : public CanBackend::Profile {
 public:
  using Profile::Profile;
  void configure(const hal::BackendSetup& setup) override;
  [[nodiscard]] std::vector<FrameStream> streams(double rate_hz) const override;
  [[nodiscard]] std::vector<RxFilter> filters() const override;
  [[nodiscard]] std::string drive_name(std::size_t i) const override;
  void bring_up() override;
  void check_faults() noexcept override;
  bool read(hal::Feedback& out) noexcept override;
  [[nodiscard]] hal::Status write(const Setpoint& sp, bool euler, std::int64_t deadline_ns) noexcept override;
  void stop() noexcept override;
  void shutdown() noexcept override;

 private:
  void configure_node(const Drive& d);
  // RPDO1 (+RPDO2 = 0) per drive with its last controlword and target, then SYNC.
  void send_cycle(std::int64_t deadline_ns) noexcept;
  // Quick stop with SYNC and RPDOs going until every enabled drive confirms (see can_backend.hpp).
  void quick_stop_and_wait() noexcept;
};

class CanBackend::RawProfile final : public CanBackend::Profile, public FrameListener {
 public:
  using Profile::Profile;
  void configure(const hal::BackendSetup& setup) override;
  [[nodiscard]] std::vector<FrameStream> streams(double rate_hz) const override;
  [[nodiscard]] std::vector<RxFilter> filters() const override;
  void attach(Master& master) noexcept override;
  [[nodiscard]] std::string drive_name(std::size_t i) const override;
  void bring_up() override;
  void check_faults() noexcept override {}
  bool read(hal::Feedback& out) noexcept override;
  [[nodiscard]] hal::Status write(const Setpoint& sp, bool euler, std::int64_t deadline_ns) noexcept override;
  void stop() noexcept override;
  void shutdown() noexcept override {}
  // FrameListener: the feedback frame, decoded into values_.
  Take take(const Frame& f, std::int64_t stamp_ns) noexcept override;

 private:
  std::array<double, kMaxAxes> last_{};    // last command, in field order [device units of rad]
  std::array<double, kMaxAxes> values_{};  // last feedback, in field order
  bool fresh_ = false;
  std::int64_t stamp_ns_ = 0;  // [ns] transport clock
};

}  // namespace rotrax::can
