#pragma once
// What every emulated device on the far side of a serial line shares,
// whatever protocol it speaks (the URG's SCIP, the AscTec LL's): the line,
// the two ways to run, and the line's own faults.
//
// Two ways to run, one device logic:
// - start()/stop(): the device on the master side of a pseudo-terminal
//   (path() is a stable link to the slave, which the driver under test opens
//   like the real tty), served by its own thread on real time;
// - attach(link, now) + step(now): on a DeviceSerial (hal/sim/serial) from a
//   simulation loop on a virtual clock: no thread, no wait, deterministic.
//
// The line's faults, asked for from any thread and carried out by the
// device's pass: disconnect_for(d) hangs up and plugs back d later, the
// device powered up again (power_up(), counted); stall_for(d) makes it deaf
// and mute for d, either holding what the host sends in the line (Stall::hold,
// a device that stops reading) or reading and losing it (Stall::drain).
//
// A device derives from it, says what powering up resets (power_up) and
// serves its protocol for one pass (serve: read what came, answer, send what
// is due; waiting at most `wait`, 0 in lockstep). Its destructor must call
// stop() first: the thread calls into the derived class.
#include <atomic>
#include <cstdint>
#include <string>
#include <thread>

#include "hal/sim/emulators/emulator_clock.hpp"
#include "hal/sim/emulators/pty_device_serial.hpp"
#include "hal/sim/serial/device_serial.hpp"
#include "hal/time.hpp"

namespace hal::sim {

class SerialDeviceEmulator {
 public:
  enum class Stall : std::uint8_t { hold, drain };

  SerialDeviceEmulator(const SerialDeviceEmulator&) = delete;
  SerialDeviceEmulator& operator=(const SerialDeviceEmulator&) = delete;

  // Creates the pty and starts the device thread. Returns 0 or an errno.
  int start();
  // Stops the thread (within 100 ms) and removes the pty.
  void stop();
  const std::string& path() const noexcept { return path_; }

  // Lockstep: the device powers up at `now` on `link` (which must outlive
  // it); no pty, no thread. Returns 0, EBUSY while its thread runs, or the
  // errno of link.plug().
  int attach(DeviceSerial& link, TimeNs now);
  // One pass at time `now` (non-decreasing): what serve() does, and the
  // faults asked for. Never waits.
  void step(TimeNs now);

  void stall_for(TimeNs duration) noexcept { stall_request_.store(duration); }
  void disconnect_for(TimeNs duration) noexcept { disconnect_request_.store(duration); }
  std::uint64_t power_ups() const noexcept { return power_ups_.load(); }

 protected:
  SerialDeviceEmulator(std::string link_path, Stall stall);
  virtual ~SerialDeviceEmulator();

  // Powering up (start, attach, the line back after a disconnect) resets
  // what the device keeps between commands.
  virtual void power_up(TimeNs now) = 0;
  // One pass of the protocol on a line that is up and not stalled.
  virtual void serve(TimeNs wait) = 0;
  // A stall has ended (the device may reschedule what fell due meanwhile).
  virtual void stall_ended(TimeNs /*now*/) {}

  TimeNs time_now() const noexcept { return lockstep_ ? lockstep_now_ : clock_.now(); }
  // The thread sleeps towards deadline (at most `wait`); false: stopped.
  bool idle_until(TimeNs deadline, TimeNs wait);
  DeviceSerial& line() noexcept { return *io_; }
  void write(const std::string& bytes);

 private:
  void run();
  void service(TimeNs wait);
  void power_up_counted(TimeNs now);

  Stall stall_mode_;
  std::string path_;
  PtyDeviceSerial pty_io_;
  DeviceSerial* io_ = nullptr;  // pty_io_, or the attached link
  bool lockstep_ = false;
  TimeNs lockstep_now_ = 0;
  std::thread thread_;
  EmulatorClock clock_;
  std::atomic<bool> stop_{false};
  TimeNs unplugged_until_ = 0;  // disconnected: plugged back at this time
  TimeNs stalled_until_ = 0;    // stalled until this time
  alignas(8) std::atomic<TimeNs> stall_request_{0};
  alignas(8) std::atomic<TimeNs> disconnect_request_{0};
  std::atomic<std::uint64_t> power_ups_{0};
};

}  // namespace hal::sim
