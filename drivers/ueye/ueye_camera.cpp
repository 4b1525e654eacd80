#include "drivers/ueye/ueye_camera.hpp"

#include <utility>

namespace drivers::ueye {

const char* to_string(CameraState s) noexcept {
  switch (s) {
    case CameraState::closed: return "closed";
    case CameraState::streaming: return "streaming";
    case CameraState::draining: return "draining";
  }
  return "?";
}

FrameHandle& FrameHandle::operator=(FrameHandle&& o) noexcept {
  if (this != &o) {
    release();
    camera_ = o.camera_;
    view_ = o.view_;
    o.camera_ = nullptr;
  }
  return *this;
}

void FrameHandle::release() noexcept {
  if (camera_ != nullptr) camera_->give_back(view_);
  camera_ = nullptr;
}

UeyeCamera::UeyeCamera(hal::VideoDevice& device, hal::Clock& clock, CameraConfig config)
    : device_(device),
      clock_(clock),
      config_(std::move(config)),
      out_(config_.ring_capacity),
      // Every buffer is out at most once, so this ring never refuses a return.
      returns_(2 * hal::VideoDevice::kMaxBuffers),
      setting_(config_.initial) {
  exposure_ns_.store(setting_.exposure);
  gain_.store(setting_.gain);
  next_open_ = clock_.now();
}

UeyeCamera::~UeyeCamera() {
  stop();
  process_returns();
  device_.close();
}

DriverStatus UeyeCamera::driver_status() const noexcept {
  DriverStatus s;
  const CameraState st = state();
  s.driver = "ueye";
  s.state = to_string(st);
  s.connected = st == CameraState::streaming;
  s.connects = static_cast<std::uint32_t>(counters_.opens.load(std::memory_order_relaxed));
  s.published = counters_.frames_delivered.load(std::memory_order_relaxed);
  s.last_message_ns = last_frame_ns_.load(std::memory_order_relaxed);
  s.rate_hz = rate_.rate_hz();
  fill_counts(s.faults, s.fault_count,
              {{"dropped", &counters_.dropped},
               {"corrupted", &counters_.corrupted},
               {"consumer full", &counters_.consumer_full},
               {"stall", &counters_.stalls},
               {"stream restart", &counters_.stream_restarts},
               {"reopen", &counters_.reopens},
               {"open failed", &counters_.open_failures},
               {"device lost", &counters_.device_lost},
               {"control error", &counters_.control_errors},
               {"no exposure control", &counters_.no_exposure_control},
               {"no gain control", &counters_.no_gain_control}});
  return s;  // no codec: V4L2 hands over whole frames
}

std::optional<FrameHandle> UeyeCamera::take_frame() noexcept {
  FrameView v;
  if (!out_.try_pop(v)) return std::nullopt;
  return FrameHandle(this, v);
}

void UeyeCamera::give_back(const FrameView& v) noexcept { returns_.try_push(BufferReturn{v.buffer_index, v.generation}); }

void UeyeCamera::process_returns() noexcept {
  BufferReturn t;
  while (returns_.try_pop(t)) {
    if (outstanding_ > 0) --outstanding_;
    if (t.generation == generation_ && state() != CameraState::closed) (void)device_.release(t.buffer_index);
  }
}

bool UeyeCamera::open_and_configure() noexcept {
  auto fail = [&](const hal::kit::Status& e) {
    note_error(e.error());
    device_.close();
    return false;
  };
  // invalid_argument from a control: the device does not have it (or not that value).
  auto no_such_control = [](const hal::kit::Status& e) {
    return !e && e.error().code() == hal::kit::Errc::invalid_argument;
  };
  hal::kit::Status e = device_.open(config_.device_path);
  if (!e) return fail(e);
  hal::VideoFormat fmt;
  if (!(e = device_.set_format(config_.width, config_.height, fmt))) return fail(e);
  double hz = 0;
  if (!(e = device_.set_frame_rate(config_.frame_rate_hz, hz))) return fail(e);
  period_ = hal::period_from_hz(hz);
  // A control the device does not have is not a failure: the other one
  // keeps the brightness (control_ is narrowed so that the controller moves
  // only what exists); any other error is.
  control_ = config_.exposure;
  e = device_.set_exposure(setting_.exposure);
  const bool exposure = e.ok();
  if (no_such_control(e)) {
    counters_.no_exposure_control.fetch_add(1, std::memory_order_relaxed);
    control_.min_exposure = control_.max_exposure = setting_.exposure;
  } else if (!exposure) {
    return fail(e);
  }
  e = device_.set_gain(setting_.gain);
  const bool gain = e.ok();
  if (no_such_control(e)) {
    counters_.no_gain_control.fetch_add(1, std::memory_order_relaxed);
    control_.min_gain = control_.max_gain = setting_.gain;
  } else if (!gain) {
    return fail(e);
  }
  has_exposure_.store(exposure, std::memory_order_relaxed);
  has_gain_.store(gain, std::memory_order_relaxed);
  if (!(e = device_.start_streaming(config_.buffer_count))) return fail(e);
  ++generation_;
  return true;
}

void UeyeCamera::begin_reopen() noexcept {
  counters_.reopens.fetch_add(1, std::memory_order_relaxed);
  set_state(CameraState::draining);
}

void UeyeCamera::handle_frame(const hal::VideoFrame& f) noexcept {
  counters_.frames.fetch_add(1, std::memory_order_relaxed);
  counters_.dropped.fetch_add(f.dropped_before, std::memory_order_relaxed);
  last_frame_ = clock_.now();
  stall_level_ = 0;
  if (f.corrupted) {
    counters_.corrupted.fetch_add(1, std::memory_order_relaxed);
    (void)device_.release(f.buffer_index);
    return;
  }
  const double mean = mean_brightness(f.data, f.width, f.height, f.stride, config_.brightness_step);
  FrameView v;
  v.data = f.data;
  v.width = f.width;
  v.height = f.height;
  v.stride = f.stride;
  v.time = f.timestamp;
  v.sequence = f.sequence;
  v.exposure = setting_.exposure;
  v.gain = setting_.gain;
  v.exposure_controlled = has_exposure_.load(std::memory_order_relaxed);
  v.gain_controlled = has_gain_.load(std::memory_order_relaxed);
  v.mean_brightness = static_cast<float>(mean);
  v.buffer_index = f.buffer_index;
  v.generation = generation_;
  if (out_.try_push(v)) {
    ++outstanding_;
    counters_.frames_delivered.fetch_add(1, std::memory_order_relaxed);
    last_frame_ns_.store(v.time, std::memory_order_relaxed);
  } else {
    counters_.consumer_full.fetch_add(1, std::memory_order_relaxed);
    (void)device_.release(f.buffer_index);
  }
  if (!config_.auto_exposure || !(v.exposure_controlled || v.gain_controlled)) return;
  const ExposureSetting next = next_exposure(control_, setting_, mean);
  if (next == setting_) return;
  hal::kit::Status e;
  if (next.exposure != setting_.exposure) e = device_.set_exposure(next.exposure);
  if (e && next.gain != setting_.gain) e = device_.set_gain(next.gain);
  if (!e) {
    counters_.control_errors.fetch_add(1, std::memory_order_relaxed);
    note_error(e.error());
    return;
  }
  setting_ = next;
  exposure_ns_.store(next.exposure, std::memory_order_relaxed);
  gain_.store(next.gain, std::memory_order_relaxed);
  counters_.exposure_changes.fetch_add(1, std::memory_order_relaxed);
}

void UeyeCamera::step(hal::TimeNs wait) {
  process_returns();
  const hal::TimeNs now = clock_.now();
  rate_.update(now, counters_.frames_delivered.load(std::memory_order_relaxed));
  switch (state()) {
    case CameraState::closed: {
      if (now < next_open_) {
        clock_.sleep_until(now + wait < next_open_ ? now + wait : next_open_);
        return;
      }
      if (!open_and_configure()) {
        counters_.open_failures.fetch_add(1, std::memory_order_relaxed);
        next_open_ = now + config_.reopen_period;
        return;
      }
      counters_.opens.fetch_add(1, std::memory_order_relaxed);
      last_frame_ = clock_.now();
      stall_level_ = 0;
      set_state(CameraState::streaming);
      return;
    }
    case CameraState::draining: {
      if (outstanding_ == 0) {
        device_.close();
        set_state(CameraState::closed);
        next_open_ = now;
        return;
      }
      // The consumer still holds frames of this mapping: wait for them.
      const hal::TimeNs nap = wait < 5 * hal::kNsPerMs ? wait : 5 * hal::kNsPerMs;
      clock_.sleep_until(now + nap);
      return;
    }
    case CameraState::streaming: {
      const hal::TimeNs stall_at = last_frame_ + config_.stall_periods * period_;
      hal::TimeNs timeout = stall_at - now;
      if (timeout > wait) timeout = wait;
      if (timeout < 0) timeout = 0;
      hal::VideoFrame f;
      const hal::kit::Result<bool> got = device_.dequeue(f, timeout);
      if (got && *got) {
        handle_frame(f);
        return;
      }
      if (got) {  // no frame within the timeout
        if (clock_.now() < stall_at) return;
        counters_.stalls.fetch_add(1, std::memory_order_relaxed);
        if (stall_level_ == 0 && device_.restart_streaming().ok()) {
          counters_.stream_restarts.fetch_add(1, std::memory_order_relaxed);
          stall_level_ = 1;
          last_frame_ = clock_.now();
          return;
        }
        begin_reopen();
        return;
      }
      note_error(got.error());
      counters_.device_lost.fetch_add(1, std::memory_order_relaxed);
      begin_reopen();
      return;
    }
  }
}

}  // namespace drivers::ueye
