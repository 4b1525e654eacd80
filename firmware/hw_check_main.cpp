// mav-hw-check: the flight image's device backends against real kernel
// drivers, run inside the booted disk image (scripts/image --check, through
// /opt/mav/sbin/mav-check). Wiring only: every part is the code that flies.
//
//   can    hal::posix::SocketCanBus + drivers::dronecan::DronecanNode on a
//          SocketCAN interface, fed by the DroneCAN device emulators
//          (hal/sim/emulators/dronecan: a battery monitor and a rangefinder,
//          each on its own SocketCAN socket) on the same interface
//   video  hal::posix::V4l2VideoDevice on a V4L2 capture device (vivid in the
//          emulator): the controls it offers, 8-bit grey, frame rate, gain and
//          exposure, mmap streaming, stop and restart; then
//          drivers::ueye::UeyeCamera streaming from it
//
//   usb    (--usb VID:PID) hal::posix::LibusbUsbBus: finds the device by its ids (libusb
//          over usbfs) and maps it to the /dev nodes its kernel driver made (sysfs)
//   elog   (--elog FILE) an estimator log after a power cut: how much of it
//          reads, record by record from the start, and what follows
//
// One line per step, "PASS|FAIL|INFO name: detail"; exit status 0 only when
// no step failed, 1 otherwise, 2 on bad arguments (main()'s declarations, --help).
#include <fcntl.h>
#include <linux/videodev2.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <string>
#include <string_view>

#include "drivers/dronecan/dronecan_node.hpp"
#include "drivers/ueye/ueye_camera.hpp"
#include "estimation/loop/estimator_log.hpp"
#include "hal/kit/command_line.hpp"
#include "hal/posix/can/socket_can_bus.hpp"
#include "hal/posix/monotonic_clock.hpp"
#include "hal/posix/usb/libusb_usb_bus.hpp"
#include "hal/posix/video/v4l2_video_device.hpp"
#include "hal/sim/emulators/dronecan/dronecan_device_emulator.hpp"

namespace {

int failures = 0;

void report(bool ok, const char* name, const std::string& detail) {
  std::printf("%s %s: %s\n", ok ? "PASS" : "FAIL", name, detail.c_str());
  std::fflush(stdout);
  if (!ok) ++failures;
}
void info(const char* name, const std::string& detail) {
  std::printf("INFO %s: %s\n", name, detail.c_str());
  std::fflush(stdout);
}
__attribute__((format(printf, 1, 2))) std::string fmt(const char* f, ...) {
  char b[256];
  va_list a;
  va_start(a, f);
  std::vsnprintf(b, sizeof b, f, a);
  va_end(a);
  return b;
}
// "ok", or the error's text (valid while r lives).
template <class T>
const char* outcome_text(const hal::kit::Result<T>& r) {
  return r ? "ok" : r.error().c_str();
}

// ---- CAN ------------------------------------------------------------------------------------
void check_can(const std::string& iface, hal::Clock& clock) {
  namespace emu = hal::sim::emulators::dronecan;
  hal::posix::SocketCanBus node_bus, battery_bus, range_bus;
  drivers::dronecan::NodeConfig cfg;
  cfg.interface_name = iface;
  cfg.node_id = 110;  // the flight image on the same bus is node 100 by default
  drivers::dronecan::DronecanNode node(node_bus, clock, cfg);
  emu::BatteryState battery;
  battery.voltage = 15.25f;
  battery.current = 7.5f;
  battery.state_of_charge_pct = 64;
  emu::RangeState range;
  range.range = 2.375f;
  emu::BatteryEmulator battery_dev(battery_bus, clock, iface, 21, [&](hal::TimeNs) { return battery; });
  emu::RangefinderEmulator range_dev(range_bus, clock, iface, 22, [&](hal::TimeNs) { return range; });

  node.start();
  const hal::TimeNs end = clock.now() + 3 * hal::kNsPerS;
  std::uint64_t batteries = 0, ranges = 0;
  msg::BatteryInfoSample last_battery;
  msg::RangeSample last_range;
  bool battery_right = true, range_right = true;
  while (clock.now() < end) {
    battery_dev.step();
    range_dev.step();
    msg::BatteryInfoSample b;
    while (node.battery_samples().try_pop(b)) {
      ++batteries;
      last_battery = b;
      battery_right = battery_right && b.source_node == 21 && std::fabs(b.voltage - battery.voltage) < 0.01f &&
                      std::fabs(b.current - battery.current) < 0.01f && b.state_of_charge_pct == 64;
    }
    msg::RangeSample r;
    while (node.range_samples().try_pop(r)) {
      ++ranges;
      last_range = r;
      range_right = range_right && r.source_node == 22 && r.valid() && std::fabs(r.range - range.range) < 0.01f;
    }
    clock.sleep_until(clock.now() + 5 * hal::kNsPerMs);
  }
  node.stop();
  const auto& c = node.counters();
  report(c.bus_opens.load() >= 1 && node_bus.is_open(), "can-open",
         fmt("SocketCanBus on %s, %llu opens, %llu bus errors", iface.c_str(),
             static_cast<unsigned long long>(c.bus_opens.load()), static_cast<unsigned long long>(c.bus_errors.load())));
  // battery 10 Hz, rangefinder 20 Hz for 3 s: allow for start-up and emulation
  report(batteries >= 15 && battery_right, "can-battery",
         fmt("%llu BatteryInfo from node 21 (emulator sent %llu transfers), last %.2f V %.2f A %u %%",
             static_cast<unsigned long long>(batteries),
             static_cast<unsigned long long>(battery_dev.counters().transfers), static_cast<double>(last_battery.voltage),
             static_cast<double>(last_battery.current), static_cast<unsigned>(last_battery.state_of_charge_pct)));
  report(ranges >= 30 && range_right, "can-range",
         fmt("%llu range Measurements from node 22 (emulator sent %llu transfers), last %.3f m",
             static_cast<unsigned long long>(ranges), static_cast<unsigned long long>(range_dev.counters().transfers),
             static_cast<double>(last_range.range)));
  report(node.node_online(21) && node.node_online(22), "can-node-status",
         fmt("NodeStatus heard %llu times; nodes 21 and 22 %s", static_cast<unsigned long long>(c.node_status_received.load()),
             node.node_online(21) && node.node_online(22) ? "online" : "not both online"));
  // Rejections by reason. A transfer abandoned because its next frame came
  // too late (and the continuation frames that then have no transfer) is
  // the emulated machine's timing, not the backend's: counted and named.
  // Any other reason fails the step.
  namespace dc = drivers::dronecan;
  std::uint64_t rejected = 0, late = 0;
  std::string reasons;
  for (std::size_t i = 0; i < dc::kRejectReasonCount; ++i) {
    const std::uint64_t n = c.rejected[i].load();
    if (n == 0) continue;
    const auto why = static_cast<dc::RejectReason>(i);
    const bool timing = why == dc::RejectReason::transfer_timeout || why == dc::RejectReason::missed_start;
    (timing ? late : rejected) += n;
    reasons += fmt(" %s %llu", std::string(dc::to_string(why)).c_str(), static_cast<unsigned long long>(n));
  }
  report(c.frames_sent.load() >= 2 && c.send_errors.load() == 0 && rejected == 0, "can-node",
         fmt("node 110 sent %llu frames (%llu send errors), received %llu frames, %llu transfers, %llu rejected, "
             "%llu late%s%s",
             static_cast<unsigned long long>(c.frames_sent.load()), static_cast<unsigned long long>(c.send_errors.load()),
             static_cast<unsigned long long>(c.frames_received.load()), static_cast<unsigned long long>(c.transfers.load()),
             static_cast<unsigned long long>(rejected), static_cast<unsigned long long>(late),
             reasons.empty() ? "" : ":", reasons.c_str()));
}

// ---- video ----------------------------------------------------------------------------------
// The controls the device offers, read with VIDIOC_QUERYCTRL (NEXT_CTRL): printed, and
// whether the ones the backend sets are there.
struct Controls {
  bool exposure_auto = false, exposure_absolute = false, gain = false;
  std::int32_t gain_min = 0, gain_max = 0;
  std::uint32_t fatal_stream_error = 0;  // vivid's "Inject Fatal Streaming Error" button, 0 = none
};
Controls list_controls(const std::string& path) {
  Controls out;
  const int fd = ::open(path.c_str(), O_RDWR | O_NONBLOCK);
  if (fd < 0) return out;
  std::string names;
  v4l2_queryctrl q{};
  q.id = V4L2_CTRL_FLAG_NEXT_CTRL;
  while (::ioctl(fd, VIDIOC_QUERYCTRL, &q) == 0) {
    if (!(q.flags & V4L2_CTRL_FLAG_DISABLED) && q.type != V4L2_CTRL_TYPE_CTRL_CLASS) {
      if (!names.empty()) names += ", ";
      names += reinterpret_cast<const char*>(q.name);
      if (q.id == V4L2_CID_EXPOSURE_AUTO) out.exposure_auto = true;
      if (q.id == V4L2_CID_EXPOSURE_ABSOLUTE) out.exposure_absolute = true;
      if (std::string_view(reinterpret_cast<const char*>(q.name)) == "Inject Fatal Streaming Error") out.fatal_stream_error = q.id;
      if (q.id == V4L2_CID_GAIN) {
        out.gain = true;
        out.gain_min = q.minimum;
        out.gain_max = q.maximum;
      }
    }
    q.id |= V4L2_CTRL_FLAG_NEXT_CTRL;
  }
  ::close(fd);
  info("video-controls", names);
  return out;
}

// Dequeues n frames; true if each came in time, in sequence order, with the format's size.
bool stream_frames(hal::posix::V4l2VideoDevice& dev, int n, const hal::VideoFormat& f, std::string& detail) {
  std::uint32_t first = 0, last = 0;
  hal::TimeNs t_first = 0, t_last = 0;
  for (int i = 0; i < n; ++i) {
    hal::VideoFrame fr;
    const hal::kit::Result<bool> got = dev.dequeue(fr, 2 * hal::kNsPerS);
    if (!got || !*got) {
      detail = fmt("frame %d: %s (errno %d)", i, got ? "no frame within 2 s" : got.error().c_str(), dev.last_errno());
      return false;
    }
    if (fr.width != f.width || fr.height != f.height || fr.bytes_used < f.width * f.height) {
      detail = fmt("frame %d is %ux%u, %u bytes", i, fr.width, fr.height, fr.bytes_used);
      (void)dev.release(fr.buffer_index);
      return false;
    }
    if (i == 0) {
      first = fr.sequence;
      t_first = fr.timestamp;
    } else if (fr.sequence <= last || fr.timestamp <= t_last) {
      detail = fmt("frame %d: sequence %u after %u", i, fr.sequence, last);
      (void)dev.release(fr.buffer_index);
      return false;
    }
    last = fr.sequence;
    t_last = fr.timestamp;
    (void)dev.release(fr.buffer_index);
  }
  const double span = hal::to_seconds(t_last - t_first);
  detail = fmt("%d frames %ux%u, sequence %u..%u, %.1f frames/s by the driver's stamps, %llu dropped since open", n, f.width,
               f.height, first, last, span > 0 ? (n - 1) / span : 0.0,
               static_cast<unsigned long long>(dev.dropped_frames()));
  return true;
}

void check_video(const std::string& path, hal::Clock& clock) {
  const Controls ctl = list_controls(path);
  hal::posix::V4l2VideoDevice dev;
  hal::kit::Status e = dev.open(path);
  report(e.ok(), "video-open", fmt("%s: %s, card '%s'", path.c_str(), outcome_text(e), dev.card().c_str()));
  if (!e) return;
  // vivid's webcam input has discrete sizes; 640x480 is one of them (the uEye's 752x480 is not)
  hal::VideoFormat f;
  e = dev.set_format(640, 480, f);
  report(e.ok() && f.width == 640 && f.height == 480, "video-format",
         fmt("GREY 640x480: %s, got %ux%u stride %u", outcome_text(e), f.width, f.height, f.bytes_per_line));
  if (!e) return;
  double hz = 0;
  e = dev.set_frame_rate(20.0, hz);
  report(e.ok() && hz > 0, "video-rate", fmt("asked 20 Hz: %s, got %.2f Hz", outcome_text(e), hz));
  if (ctl.gain) {
    const std::int32_t g = ctl.gain_min + (ctl.gain_max - ctl.gain_min) / 3;
    e = dev.set_gain(g);
    report(e.ok(), "video-gain", fmt("gain %d (range %d..%d): %s", g, ctl.gain_min, ctl.gain_max, outcome_text(e)));
  } else {
    info("video-gain", "the device offers no gain control");
  }
  const hal::kit::Status ee = dev.set_exposure(8 * hal::kNsPerMs);
  const bool has_exposure = ctl.exposure_auto && ctl.exposure_absolute;
  // Without the controls the backend must say the control is rejected (invalid_argument), not pretend
  report(has_exposure ? ee.ok() : !ee && ee.error().code() == hal::kit::Errc::invalid_argument, "video-exposure",
         fmt("exposure 8 ms: %s (device has exposure_auto %s, exposure_absolute %s)", outcome_text(ee),
             ctl.exposure_auto ? "yes" : "no", ctl.exposure_absolute ? "yes" : "no"));
  e = dev.start_streaming(4);
  report(e.ok() && dev.buffer_count() >= 2, "video-stream",
         fmt("mmap streaming: %s, %u buffers", outcome_text(e), dev.buffer_count()));
  if (!e) return;
  std::string detail;
  const bool frames_ok = stream_frames(dev, 20, f, detail);
  report(frames_ok, "video-frames", detail);
  e = dev.restart_streaming();
  detail.clear();
  bool ok = e.ok() && stream_frames(dev, 10, f, detail);
  report(ok, "video-restart", fmt("STREAMOFF/STREAMON keeping the ring: %s; ", outcome_text(e)) + detail);
  e = dev.stop_streaming();
  report(e.ok() && !dev.streaming(), "video-stop", fmt("stop: %s", outcome_text(e)));
  e = dev.start_streaming(4);
  detail.clear();
  ok = e.ok() && stream_frames(dev, 10, f, detail);
  report(ok, "video-start-again", fmt("new ring: %s; ", outcome_text(e)) + detail);
  dev.close();

  // The camera driver on the same device.
  drivers::ueye::CameraConfig cc;
  cc.device_path = path;
  cc.width = 640;
  cc.height = 480;
  hal::posix::V4l2VideoDevice cam_dev;
  drivers::ueye::UeyeCamera cam(cam_dev, clock, cc);
  cam.start();
  std::uint64_t taken = 0, taken_after_fault = 0;
  std::uint64_t flagged = 0;  // frames marked as taken with the device's own exposure
  float brightness = 0;
  bool injected = false;
  const hal::TimeNs start = clock.now();
  const hal::TimeNs end = start + (ctl.fatal_stream_error != 0 ? 5 : 3) * hal::kNsPerS;
  while (clock.now() < end) {
    if (auto h = cam.take_frame()) {
      ++taken;
      if (injected) ++taken_after_fault;
      brightness = h->view().mean_brightness;
      if (!h->view().exposure_controlled) ++flagged;
    } else {
      clock.sleep_until(clock.now() + 5 * hal::kNsPerMs);
    }
    // Halfway, vivid's own fault: the queue errors (DQBUF says EIO) until the
    // buffers are freed; the driver must notice, reopen and stream again.
    if (!injected && ctl.fatal_stream_error != 0 && clock.now() > start + 2 * hal::kNsPerS) {
      const int fd = ::open(path.c_str(), O_RDWR | O_NONBLOCK);
      v4l2_control c{};
      c.id = ctl.fatal_stream_error;
      c.value = 1;
      const int r = fd < 0 ? -1 : ::ioctl(fd, VIDIOC_S_CTRL, &c);
      info("ueye-fault", fmt("fatal streaming error injected through a second handle: %s", r == 0 ? "ok" : std::strerror(errno)));
      if (fd >= 0) ::close(fd);
      injected = r == 0;
    }
  }
  cam.stop();
  const auto& cn = cam.counters();
  const std::string why =
      fmt("%llu frames taken, %llu opens, %llu open failures (last error %s), exposure %s, gain %s (now %d), "
          "%llu exposure changes, mean brightness %.1f",
          static_cast<unsigned long long>(taken), static_cast<unsigned long long>(cn.opens.load()),
          static_cast<unsigned long long>(cn.open_failures.load()), cam.last_error() ? hal::kit::to_string(*cam.last_error()) : "none",
          cam.exposure_controlled() ? "controlled" : "the device's own", cam.gain_controlled() ? "controlled" : "the device's own",
          cam.exposure().gain, static_cast<unsigned long long>(cn.exposure_changes.load()), static_cast<double>(brightness));
  // Without manual exposure (vivid) the camera runs on gain alone and flags every frame so.
  const bool flags_right = has_exposure ? flagged == 0 && cam.exposure_controlled()
                                        : flagged == taken && !cam.exposure_controlled() && cn.no_exposure_control.load() >= 1;
  report(taken >= 10 && flags_right && cam.gain_controlled() == ctl.gain, "ueye-camera", why);
  if (injected) {
    report(cn.device_lost.load() + cn.stalls.load() >= 1 && cn.opens.load() >= 2 && taken_after_fault >= 10, "ueye-recovers",
           fmt("after the fault: %llu device lost, %llu stalls, %llu stream restarts, %llu reopens, %llu opens, "
               "%llu frames taken after it",
               static_cast<unsigned long long>(cn.device_lost.load()), static_cast<unsigned long long>(cn.stalls.load()),
               static_cast<unsigned long long>(cn.stream_restarts.load()), static_cast<unsigned long long>(cn.reopens.load()),
               static_cast<unsigned long long>(cn.opens.load()), static_cast<unsigned long long>(taken_after_fault)));
  } else if (ctl.fatal_stream_error != 0) {
    report(false, "ueye-recovers", "the fault could not be injected");
  }
}

// ---- USB ------------------------------------------------------------------------------------
void check_usb(std::uint16_t vendor, std::uint16_t product) {
  hal::posix::LibusbUsbBus bus;
  std::vector<hal::UsbDevice> found;
  const hal::kit::Status e = bus.find(vendor, product, found);
  report(e.ok() && found.size() == 1, "usb-find",
         fmt("%04x:%04x: %s, %zu found", vendor, product, outcome_text(e), found.size()));
  if (found.empty()) return;
  const hal::UsbDevice& d = found.front();
  std::vector<std::string> nodes;
  const hal::kit::Status n = bus.device_nodes(d, nodes);
  std::string list;
  for (const std::string& s : nodes) list += (list.empty() ? "" : " ") + s;
  report(n.ok() && !nodes.empty(), "usb-nodes",
         fmt("bus %u address %u port %s: %s, nodes: %s", d.bus, d.address, d.port_path.c_str(), outcome_text(n),
             list.empty() ? "none" : list.c_str()));
}

// ---- estimator log --------------------------------------------------------------------------
// Decodes from the start until the first record that does not check out. A log cut by a
// power cut must read whole up to there, and what is left must be less than one of the
// writer's blocks (the one being written) with no good record after it.
void check_elog(const std::string& path) {
  namespace el = estimation::loop;
  std::string error;
  const std::vector<std::uint8_t> data = el::read_log_file(path, error);
  if (!error.empty()) {
    report(false, "elog-read", path + ": " + error);
    return;
  }
  const std::span<const std::uint8_t> all(data);
  const bool magic = data.size() >= sizeof el::kLogMagic && std::memcmp(data.data(), el::kLogMagic, sizeof el::kLogMagic) == 0;
  std::size_t pos = magic ? sizeof el::kLogMagic : 0;
  std::uint64_t prefix_records = 0;
  el::DecodeError stop = el::DecodeError::none;
  while (magic && pos < data.size()) {
    el::Record r;
    std::size_t used = 0;
    stop = el::LogReader::decode(all.subspan(pos), r, used);
    if (stop != el::DecodeError::none) break;
    pos += used;
    ++prefix_records;
  }
  el::LogReader whole(all);
  el::Record r;
  while (whole.next(r)) {
  }
  const std::size_t tail = data.size() - pos;
  report(magic && prefix_records > 0 && tail < el::LogBlock::kCapacity && whole.records() == prefix_records, "elog",
         fmt("%s: %zu bytes, %s, %llu records read whole from the start (%zu bytes), then %zu bytes (%s); "
             "resynchronising reader finds %llu records in all",
             path.c_str(), data.size(), magic ? "MAVELOG2" : "no magic", static_cast<unsigned long long>(prefix_records),
             pos, tail, tail == 0 ? "none" : el::to_string(stop), static_cast<unsigned long long>(whole.records())));
}

}  // namespace

static int run_program(int argc, char** argv) {
  std::string can = "vcan0", video = "/dev/video0", elog;
  unsigned usb_vendor = 0, usb_product = 0;
  bool usb = false;
  // "VID:PID", each 1 to 4 hex digits.
  auto hex16 = [](std::string_view t, unsigned& out) {
    const auto r = std::from_chars(t.data(), t.data() + t.size(), out, 16);
    return !t.empty() && t.size() <= 4 && r.ec == std::errc{} && r.ptr == t.data() + t.size();
  };
  hal::kit::CommandLine cl("mav-hw-check",
                           "The flight image's device backends against real kernel drivers (inside the booted disk\n"
                           "image): one line per step, \"PASS|FAIL|INFO name: detail\".");
  cl.text("--can", can, "IFACE|none", "the SocketCAN interface of the DroneCAN check")
      .text("--video", video, "DEV|none", "the V4L2 capture device of the camera check")
      .value("--usb", "VID:PID", "find this USB device (ids in hex) and the /dev nodes its driver made",
             [&](std::string_view v) -> std::string {
               const auto colon = v.find(':');
               usb = colon != std::string_view::npos && hex16(v.substr(0, colon), usb_vendor) &&
                     hex16(v.substr(colon + 1), usb_product);
               return usb ? std::string() : "needs VID:PID, each 1 to 4 hex digits";
             })
      .text("--elog", elog, "FILE", "an estimator log after a power cut: how much of it reads")
      .epilog("Exit status: 0 when no step failed, 1 otherwise, 2 on bad arguments, 70 an internal error.");
  if (const auto rc = cl.parse(argc, argv)) return *rc;
  hal::posix::MonotonicClock clock;
  if (can != "none") check_can(can, clock);
  if (video != "none") check_video(video, clock);
  if (usb) check_usb(static_cast<std::uint16_t>(usb_vendor), static_cast<std::uint16_t>(usb_product));
  if (!elog.empty()) check_elog(elog);
  std::printf("mav-hw-check: %d failed\n", failures);
  return failures == 0 ? 0 : 1;
}

// Any exception during the work: one line and exit 70 (hal/kit/command_line.hpp), never an abort.
int main(int argc, char** argv) {
  return hal::kit::run_main("mav-hw-check", [&] { return run_program(argc, argv); });
}
