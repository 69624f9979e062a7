// Test helpers: a simulated gimbal on a free loopback port (or a pty) and a backend set up for it.
#pragma once

#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <thread>

#include "../support/cycle_time.hpp"
#include "gimbal.hpp"
#include "rotrax/hal/backend.hpp"
#include "rotrax/modbus/backend.hpp"

namespace rotrax::modbus::test {

inline sim::GimbalOptions tcp_gimbal(std::size_t axes = 3) {
  sim::GimbalOptions o;
  o.port = 0;  // a free port, chosen by the kernel
  o.axes = axes;
  o.servo.max_acceleration = 0.0;  // first-order settling without overshoot: exact targets in tests
  return o;
}

inline sim::GimbalOptions rtu_gimbal(std::size_t axes = 3) {
  sim::GimbalOptions o = tcp_gimbal(axes);
  o.rtu = true;
  return o;
}

inline ModbusConfig config_for(const sim::ModbusGimbal& g, bool rtu) {
  ModbusConfig c;
  if (rtu) {
    c.transport = Transport::rtu;
    c.device = g.pty_path();
  } else {
    c.port = g.port();
  }
  c.response_timeout_s = 0.2;  // generous: the machine is shared; tests that need timeouts set their own
  c.watchdog_ms = 2000;        // likewise: a stalled test process must not trip the gimbal
  c.reconnect_initial_s = 0.01;
  c.reconnect_max_s = 0.04;
  return c;
}

inline hal::BackendSetup joints_setup(std::size_t axes = 3, double period_s = 0.01) {
  hal::BackendSetup s;
  s.stream = hal::CommandKind::joints;
  for (std::size_t i = 0; i < axes; ++i) s.axis_names.push_back(std::string(1, static_cast<char>('a' + i)));
  s.period_s = period_s;
  return s;
}

inline Setpoint joints(std::initializer_list<double> pos) {
  Setpoint sp;
  std::size_t i = 0;
  for (double p : pos) sp.joint_pos[i++] = p;
  sp.joint_count = static_cast<std::uint8_t>(i);
  return sp;
}

// Runs read()+write() cycles (about 2 ms apart) until `done` holds or `limit` cycles passed; the
// limit only bounds a broken run, it is no timing criterion. Returns whether `done` held.
inline bool cycle_until(hal::Backend& b, const Setpoint& sp, const std::function<bool(hal::Status, hal::Status)>& done,
                        int limit = 3000) {
  hal::Feedback fb;
  for (int i = 0; i < limit; ++i) {
    const hal::Status r = b.read(rotrax::test::monotonic_now(), fb);
    const hal::Status w = b.write(rotrax::test::monotonic_now(), sp);
    if (done(r, w)) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return false;
}

}  // namespace rotrax::modbus::test
