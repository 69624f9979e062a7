// The raw-frame profile of the CAN backend: devices that take angles in plain frames (no
// CANopen). One command frame per cycle (one field per joint, in the config's joint order, plus an
// optional SYNC); an optional feedback frame decoded here (the master hands it over as a
// FrameListener). No stop command exists: stop repeats the last command (hold).
#include <algorithm>
#include <span>
#include <string>
#include <vector>

#include "can_backend_detail.hpp"
#include "can_profile.hpp"

namespace rotrax::can {

std::unique_ptr<CanBackend::Profile> CanBackend::make_raw_profile(CanBackend& b) {
  return std::make_unique<RawProfile>(b);
}

void CanBackend::RawProfile::configure(const hal::BackendSetup& /*setup*/) {
  // The command frame's fields follow the config's joint order; drives_ follow the axes.
  std::sort(b_.drives_.begin(), b_.drives_.end(), [](const Drive& x, const Drive& y) { return x.joint < y.joint; });
}

std::vector<FrameStream> CanBackend::RawProfile::streams(double rate) const {
  const CanConfig& c = b_.config_;
  std::vector<FrameStream> s;
  s.push_back({"command", c.raw_command.len, c.raw_command.extended, rate});
  if (c.raw_feedback) s.push_back({"feedback", c.raw_feedback->len, c.raw_feedback->extended, rate});
  if (c.raw_sync) s.push_back({"SYNC", 0, false, rate});
  return s;
}

std::vector<RxFilter> CanBackend::RawProfile::filters() const {
  const auto& fb = b_.config_.raw_feedback;
  if (!fb) return {};
  return {{fb->id, fb->extended ? 0x1FFFFFFFu : 0x7FFu, fb->extended}};
}

void CanBackend::RawProfile::attach(Master& master) noexcept {
  master.listen(b_.config_.raw_feedback ? this : nullptr);
}

std::string CanBackend::RawProfile::drive_name(std::size_t i) const {
  return "joint '" + b_.drives_[i].joint->name + "'";
}

FrameListener::Take CanBackend::RawProfile::take(const Frame& f, std::int64_t stamp_ns) noexcept {
  const RawLayout& layout = *b_.config_.raw_feedback;
  if (f.id != layout.id || f.extended != layout.extended) return Take::not_mine;
  if (!decode_raw(layout, f, values_)) return Take::malformed;
  fresh_ = true;
  stamp_ns_ = stamp_ns;
  return Take::taken;
}

void CanBackend::RawProfile::bring_up() {
  if (!b_.config_.raw_feedback) return;
  const std::int64_t deadline = b_.bus_->now_ns() + detail::to_ns(b_.config_.boot_timeout_s);
  b_.master_->poll();
  while (!std::exchange(fresh_, false)) {
    if (!b_.bus_->wait_readable(deadline)) {
      throw CanError("CAN " + b_.config_.interface + ": no feedback frame within " +
                     detail::fmt("%g", b_.config_.boot_timeout_s) + " s");
    }
    b_.master_->poll();
  }
  for (std::size_t i = 0; i < b_.drives_.size(); ++i) last_[i] = values_[i];
}

bool CanBackend::RawProfile::read(hal::Feedback& out) noexcept {
  const bool feedback = b_.config_.raw_feedback.has_value();
  const bool fresh = std::exchange(fresh_, false) && feedback;
  for (const Drive& d : b_.drives_) {
    const auto field = static_cast<std::size_t>(d.joint - b_.config_.joints.data());
    out.position[d.axis] = feedback ? values_[field] : last_[field];
    out.velocity[d.axis] = 0.0;
  }
  out.fresh = fresh;
  out.stamp_ns = stamp_ns_;
  return fresh;
}

hal::Status CanBackend::RawProfile::write(const Setpoint& sp, bool euler, std::int64_t deadline) noexcept {
  std::array<double, kMaxAxes> field{};
  for (const Drive& d : b_.drives_) {
    const auto f = static_cast<std::size_t>(d.joint - b_.config_.joints.data());
    const double angle = euler ? sp.euler[static_cast<Eigen::Index>(d.axis)] : sp.joint_pos[d.axis];
    // Scale, sign and offset apply here too: field value = angle in device terms.
    const double device = d.joint->scale.sign * (angle - d.joint->scale.offset);
    if (!b_.stopped_) last_[f] = device;
    field[f] = last_[f];
  }
  const std::span<const double> values(field.data(), b_.drives_.size());
  (void)b_.master_->send(encode_raw(b_.config_.raw_command, values), deadline);
  if (b_.config_.raw_sync) (void)b_.master_->send(canopen::sync(), deadline);
  return hal::Status::ok;
}

void CanBackend::RawProfile::stop() noexcept {
  // Plain-frame devices have no stop command: repeat the last command (hold).
  (void)b_.master_->send(encode_raw(b_.config_.raw_command, std::span<const double>(last_.data(), b_.drives_.size())),
                         b_.bus_->now_ns() + b_.period_ns_);
}

}  // namespace rotrax::can
