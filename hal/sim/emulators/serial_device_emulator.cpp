#include "hal/sim/emulators/serial_device_emulator.hpp"

#include <cerrno>
#include <utility>

#include "hal/kit/thread_guard.hpp"

namespace hal::sim {

SerialDeviceEmulator::SerialDeviceEmulator(std::string link_path, Stall stall)
    : stall_mode_(stall), path_(link_path), pty_io_(std::move(link_path)) {}

SerialDeviceEmulator::~SerialDeviceEmulator() { stop(); }

int SerialDeviceEmulator::start() {
  if (thread_.joinable() || lockstep_) return 0;
  const int e = pty_io_.plug();
  if (e != 0) return e;
  path_ = pty_io_.path();
  io_ = &pty_io_;
  power_up_counted(clock_.now());
  stop_.store(false);
  thread_ = std::thread([this] { hal::kit::run_guarded("device emulator", [this] { run(); }); });
  return 0;
}

void SerialDeviceEmulator::stop() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
  pty_io_.unplug();  // only the pty is ours to remove: an attached link belongs to the caller
}

int SerialDeviceEmulator::attach(DeviceSerial& link, TimeNs now) {
  if (thread_.joinable()) return EBUSY;
  const int e = link.plug();
  if (e != 0) return e;
  io_ = &link;
  lockstep_ = true;
  lockstep_now_ = now;
  unplugged_until_ = stalled_until_ = 0;
  power_up_counted(now);
  return 0;
}

void SerialDeviceEmulator::step(TimeNs now) {
  if (!lockstep_) return;
  if (now > lockstep_now_) lockstep_now_ = now;
  service(0);
}

void SerialDeviceEmulator::power_up_counted(TimeNs now) {
  power_up(now);
  power_ups_.fetch_add(1);
}

void SerialDeviceEmulator::write(const std::string& bytes) {
  io_->write(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
}

void SerialDeviceEmulator::run() {
  while (!stop_.load()) service(10 * kNsPerMs);
}

bool SerialDeviceEmulator::idle_until(TimeNs deadline, TimeNs wait) {
  if (wait <= 0) return true;
  const TimeNs now = time_now();
  return clock_.sleep_until(deadline - now < wait ? deadline : now + wait, stop_);
}

void SerialDeviceEmulator::service(TimeNs wait) {
  if (unplugged_until_ > 0) {
    if (time_now() < unplugged_until_) {
      idle_until(unplugged_until_, wait);
      return;
    }
    unplugged_until_ = 0;
    io_->plug();
    power_up_counted(time_now());  // power-cycled
    return;
  }
  const TimeNs disconnect = disconnect_request_.exchange(0);
  if (disconnect > 0) {
    io_->unplug();
    unplugged_until_ = time_now() + disconnect;
    return;
  }
  const TimeNs stall = stall_request_.exchange(0);
  if (stall > 0) stalled_until_ = time_now() + stall;
  if (stalled_until_ > 0) {
    if (time_now() < stalled_until_) {
      if (stall_mode_ == Stall::hold) {
        idle_until(stalled_until_, wait);  // what the host sends waits in the line
      } else {
        std::uint8_t lost[256];
        const TimeNs slice = wait < EmulatorClock::kSlice ? wait : EmulatorClock::kSlice;
        io_->read(lost, sizeof lost, slice);  // what arrives now is lost
      }
      return;
    }
    stalled_until_ = 0;
    stall_ended(time_now());
  }
  serve(wait);
}

}  // namespace hal::sim
