#include "rotrax/can/master.hpp"

#include <cstdio>

namespace rotrax::can {
namespace {

using namespace canopen;

std::int64_t to_ns(double s) noexcept { return static_cast<std::int64_t>(s * 1e9); }

std::string hex(std::uint32_t v, int digits) {
  char b[16];
  std::snprintf(b, sizeof b, "0x%0*X", digits, v);
  return b;
}

std::string object_name(ObjectAddress at) { return hex(at.index, 4) + ":" + hex(at.sub, 2).substr(2); }

}  // namespace

Master::Master(Transport& bus, std::span<const std::uint8_t> nodes, CandumpLog* log)
    : bus_(bus), log_(log), realtime_offset_ns_(bus.realtime_offset_ns()) {
  nodes_.reserve(nodes.size());
  for (std::uint8_t n : nodes) {
    NodeStatus s;
    s.node = n;
    nodes_.push_back(s);
  }
}

std::error_code Master::send(const Frame& f, std::int64_t deadline_ns) noexcept {
  const std::error_code ec = send_within(bus_, f, deadline_ns);
  if (ec) {
    ++counters_.tx_dropped;
    return ec;
  }
  ++counters_.tx_frames;
  if (log_ != nullptr) log_->write(f, bus_.now_ns() + realtime_offset_ns_);
  return ec;
}

void Master::poll(std::size_t max_frames) noexcept {
  realtime_offset_ns_ = bus_.realtime_offset_ns();
  Frame f;
  for (std::size_t i = 0; i < max_frames; ++i) {
    if (bus_.receive(f)) return;
    ++counters_.rx_frames;
    if (log_ != nullptr) log_->write(f, f.stamp_ns);
    dispatch(f);
  }
}

NodeStatus* Master::find(std::uint8_t node) noexcept {
  for (NodeStatus& s : nodes_) {
    if (s.node == node) return &s;
  }
  return nullptr;
}

void Master::dispatch(const Frame& f) noexcept {
  if (f.error) {
    ++counters_.error_frames;
    bus_state_ = bus_state_after(f, bus_state_);
    return;
  }
  if (listener_ != nullptr) {
    switch (listener_->take(f, f.stamp_ns - realtime_offset_ns_)) {
      case FrameListener::Take::not_mine: break;
      case FrameListener::Take::taken: return;
      case FrameListener::Take::malformed: ++counters_.malformed_frames; return;
    }
  }
  if (f.extended || f.rtr) {
    ++counters_.ignored_frames;
    return;
  }
  const std::uint32_t base = f.id & 0x780;
  const auto node_id = static_cast<std::uint8_t>(f.id & 0x7F);
  NodeStatus* n = find(node_id);
  switch (base) {
    case 0x700: {  // heartbeat / boot-up
      const auto hb = decode_heartbeat(f);
      if (!hb) {
        ++counters_.malformed_frames;
        return;
      }
      heard_.set(hb->node);
      if (n == nullptr) {
        ++counters_.ignored_frames;
        return;
      }
      n->nmt = hb->state;
      n->last_heartbeat_ns = bus_.now_ns();
      if (hb->state == NmtState::boot_up) {
        ++n->boot_ups;
        n->nmt = NmtState::pre_operational;  // a node enters pre-operational right after boot-up
      }
      return;
    }
    case 0x080: {  // EMCY (0x080 itself is SYNC, which only others send)
      if (node_id == 0) {
        ++counters_.ignored_frames;
        return;
      }
      const auto e = decode_emcy(f);
      if (!e) {
        ++counters_.malformed_frames;
        return;
      }
      heard_.set(node_id);
      if (n == nullptr) {
        ++counters_.ignored_frames;
        return;
      }
      ++n->emcy_count;
      n->last_emcy = *e;
      return;
    }
    case 0x180:
    case 0x280: {  // TPDO1 / TPDO2
      if (n == nullptr) {
        ++counters_.ignored_frames;
        return;
      }
      if (base == 0x180) {
        const auto s = decode_tpdo1(f, node_id);
        if (!s) {
          ++counters_.malformed_frames;
          return;
        }
        n->statusword = s->statusword;
        n->position = s->position;
        n->has_status = true;
        n->fresh = true;
        n->stamp_ns = f.stamp_ns - realtime_offset_ns_;
      } else {
        const auto v = decode_tpdo2(f, node_id);
        if (!v) {
          ++counters_.malformed_frames;
          return;
        }
        n->velocity = *v;
      }
      return;
    }
    case 0x580: {  // SDO response
      const auto m = decode_sdo(f);
      if (!m) {
        ++counters_.malformed_frames;
        return;
      }
      heard_.set(m->node);
      if (!sdo_waiting_ || m->node != sdo_node_) {
        ++counters_.unexpected_sdo;
        return;
      }
      sdo_reply_ = *m;
      sdo_done_ = true;
      return;
    }
    default: ++counters_.ignored_frames; return;
  }
}

void Master::nmt(NmtCommand command, std::uint8_t node) {
  const std::error_code ec = send(canopen::nmt(command, node), bus_.now_ns() + to_ns(0.01));
  if (ec) {
    throw CanError(
        "CAN " + std::string(bus_.name()) + ": cannot send NMT " + hex(static_cast<std::uint8_t>(command), 2) +
        " to node " + std::to_string(node) + ": " + ec.message() +
        (ec == std::errc::no_buffer_space ? " (bus-off or nobody acknowledging: check wiring, bitrate, termination)"
                                          : ""));
  }
  // The master's view follows its own commands; heartbeats confirm (or contradict) it.
  for (NodeStatus& s : nodes_) {
    if (node != 0 && s.node != node) continue;
    if (command == NmtCommand::start) s.nmt = NmtState::operational;
    if (command == NmtCommand::stop) s.nmt = NmtState::stopped;
    if (command == NmtCommand::enter_pre_operational) s.nmt = NmtState::pre_operational;
  }
}

void Master::wait_boot_up(std::span<const std::uint32_t> since, double timeout_s) {
  const std::int64_t deadline = bus_.now_ns() + to_ns(timeout_s);
  for (;;) {
    poll();
    bool all = true;
    for (std::size_t i = 0; i < nodes_.size(); ++i) all = all && nodes_[i].boot_ups > since[i];
    if (all) return;
    if (!bus_.wait_readable(deadline)) {
      poll();
      std::string missing;
      for (std::size_t i = 0; i < nodes_.size(); ++i) {
        if (nodes_[i].boot_ups <= since[i]) missing += (missing.empty() ? "" : ", ") + std::to_string(nodes_[i].node);
      }
      if (missing.empty()) return;
      char t[32];
      std::snprintf(t, sizeof t, "%g", timeout_s);
      throw CanError("CAN " + std::string(bus_.name()) + ": node " + missing + " sent no boot-up within " + t +
                     " s of NMT reset node (nodes heard on the bus: " + heard_list() +
                     "); wrong node id, or the drive is off or on another bus");
    }
  }
}

SdoMessage Master::sdo_transfer(const Frame& request, double timeout_s, const char* what) {
  const auto req = decode_sdo(request);
  sdo_node_ = req->node;
  sdo_waiting_ = true;
  sdo_done_ = false;
  const std::string name = "CAN " + std::string(bus_.name()) + ": node " + std::to_string(sdo_node_) + ": SDO " + what;
  const std::int64_t deadline = bus_.now_ns() + to_ns(timeout_s);
  if (const std::error_code ec = send(request, deadline)) {
    sdo_waiting_ = false;
    throw CanError(name + ": cannot send: " + ec.message());
  }
  while (!sdo_done_) {
    if (!bus_.wait_readable(deadline)) {
      poll();
      if (sdo_done_) break;
      sdo_waiting_ = false;
      char t[32];
      std::snprintf(t, sizeof t, "%g", timeout_s);
      throw CanError(name + ": no response within " + t + " s (timeout; is node " + std::to_string(sdo_node_) +
                     " on the bus and in pre-operational or operational?)");
    }
    poll();
  }
  sdo_waiting_ = false;
  if (sdo_reply_.kind == SdoKind::abort) {
    throw CanError(name + ": aborted by the drive with " + hex(sdo_reply_.value, 8) + " (" +
                   std::string(abort_text(sdo_reply_.value)) + ")");
  }
  if (!(sdo_reply_.at == req->at)) {
    throw CanError(name + ": the response is for object " + object_name(sdo_reply_.at));
  }
  return sdo_reply_;
}

void Master::sdo_write(std::uint8_t node, ObjectAddress at, std::uint32_t value, std::uint8_t size, double timeout_s) {
  const std::string what = "write " + object_name(at) + " = " + hex(value, 2 * size);
  const SdoMessage m = sdo_transfer(sdo_download(node, at, value, size), timeout_s, what.c_str());
  if (m.kind != SdoKind::download_ack)
    throw CanError("CAN: node " + std::to_string(node) + ": SDO " + what + ": unexpected reply");
}

std::uint32_t Master::sdo_read(std::uint8_t node, ObjectAddress at, double timeout_s) {
  const std::string what = "read " + object_name(at);
  const SdoMessage m = sdo_transfer(sdo_upload(node, at), timeout_s, what.c_str());
  if (m.kind != SdoKind::upload_reply)
    throw CanError("CAN: node " + std::to_string(node) + ": SDO " + what + ": unexpected reply");
  return m.value;
}

std::string Master::heard_list() const {
  std::string s;
  for (std::size_t i = 1; i < heard_.size(); ++i) {
    if (heard_.test(i)) s += (s.empty() ? "" : ", ") + std::to_string(i);
  }
  return s.empty() ? "none" : s;
}

}  // namespace rotrax::can
