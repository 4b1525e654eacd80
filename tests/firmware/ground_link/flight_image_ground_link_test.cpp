// The flight image with --gcs: a ground station (the codec on a UDP socket on
// 127.0.0.1) sees its telemetry, has a signed command acknowledged and an
// unsigned one denied; a key file others can read stops the image before it
// starts.
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <catch2/catch.hpp>
#include <chrono>
#include <fstream>
#include <functional>
#include <sstream>
#include <optional>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "firmware/ground_link/ground_link.hpp"
#include "firmware/vehicle_description.hpp"
#include "hal/posix/serial/pty_pair.hpp"
#include "hal/posix/udp/udp_port.hpp"

namespace ml = drivers::mavlink;

namespace {
constexpr std::uint32_t kLoopback = 0x7F000001;

std::string temp_path(const std::string& tag) { return std::string("/tmp/mav_gcs_test_") + tag + "_" + std::to_string(::getpid()); }

// Starts the image with args, stderr to log; returns its pid.
pid_t spawn(const std::vector<std::string>& args, const std::string& log) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::FILE* f = std::freopen(log.c_str(), "w", stderr);
    (void)f;
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(MAV_FLIGHT_IMAGE));
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(MAV_FLIGHT_IMAGE, argv.data());
    ::_exit(127);
  }
  return pid;
}

int wait_exit(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string read_all(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

std::string write_key(const std::string& tag, mode_t mode) {
  const std::string p = temp_path(tag);
  std::ofstream(p) << "5a5a5a5a5a5a5a5a5a5a5a5a5a5a5a5a5a5a5a5a5a5a5a5a5a5a5a5a5a5a5a5a\n";
  ::chmod(p.c_str(), mode);
  return p;
}

template <class M>
void send(hal::posix::UdpPort& gcs, const M& m, ml::Signer* signer, std::uint8_t& seq) {
  std::array<std::uint8_t, ml::kMaxFrameBytes> buf;
  ml::FrameHeader h;
  h.seq = seq++;
  h.system_id = 255;
  h.component_id = 190;
  const std::size_t n = ml::encode(m, h, buf.data(), buf.size(), signer);
  REQUIRE(gcs.send(buf.data(), n).ok());
}

// The ground station's side of the link: the shared key (the one write_key
// writes), a decoder that verifies with it and a signer that signs with it.
struct GroundStation {
  ml::SigningKey key{};
  ml::MavlinkDecoder decoder;
  ml::Signer signer;
  std::uint8_t seq = 0;
  GroundStation() {
    key.fill(0x5A);
    decoder.set_signing_key(key);
    signer.key = key;
    signer.timestamp = ml::signing_timestamp_from_unix_ns(
        std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count());
  }
};

// The image started with --gcs `gcs`, a key file of the shared key and
// `extra` arguments, for 20 s at most; and the ground station's side of it.
// `tag` names its temporary files, removed at the end.
struct ImageRun {
  std::string key_path, log;
  GroundStation g;
  pid_t pid = -1;
  ImageRun(const std::string& tag, const std::string& gcs, const std::vector<std::string>& extra = {})
      : key_path(write_key("key_" + tag, 0600)), log(temp_path("log_" + tag)) {
    std::vector<std::string> args{"--no-realtime", "--no-devices", "--status-period", "0", "--run-for", "20",
                                  "--gcs", gcs, "--gcs-key", key_path};
    args.insert(args.end(), extra.begin(), extra.end());
    pid = spawn(args, log);
  }
  ImageRun(const ImageRun&) = delete;
  ImageRun& operator=(const ImageRun&) = delete;
  ~ImageRun() {
    ::unlink(key_path.c_str());
    ::unlink(log.c_str());
  }
  // Stops the image (SIGTERM): its exit status; its stderr into err.
  int stop(std::string& err) {
    ::kill(pid, SIGTERM);
    const int rc = wait_exit(pid);
    err = read_all(log);
    return rc;
  }
};

// A ground station's UDP socket on 127.0.0.1, any port.
void open_udp(hal::posix::UdpPort& gcs) {
  hal::posix::UdpConfig gc;
  gc.local = {kLoopback, 0};
  REQUIRE(gcs.open(gc).ok());
}

// Reads the image's bytes with `read` (into the buffer; 0: none this time)
// until done() or `limit`, decoding each frame to on_frame; after each read,
// after_read() (what the ground station sends once it has heard the image).
// Over UDP each datagram ends its frames (flush); over a serial stream a
// frame may straddle reads.
struct Exchange {
  std::function<std::size_t(std::span<std::uint8_t>)> read;
  bool datagrams = true;
  std::chrono::seconds limit{15};
  std::function<bool()> done;
  std::function<void(const ml::Frame&)> on_frame;
  std::function<void()> after_read = [] {};
};

void run(ml::MavlinkDecoder& d, const Exchange& x) {
  std::array<std::uint8_t, 2048> buf{};
  const auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - t0 < x.limit && !x.done()) {
    const std::size_t n = x.read(buf);
    for (std::size_t i = 0; i < n; ++i) {
      for (auto e = d.feed(buf[i]); e != ml::MavlinkEvent::none; e = d.next()) {
        if (e == ml::MavlinkEvent::frame) x.on_frame(d.frame());
      }
    }
    if (x.datagrams) {
      while (d.flush() != ml::MavlinkEvent::none) {
      }
    }
    x.after_read();
  }
}

// One datagram from the image, or 0 after a short sleep when none is there.
std::function<std::size_t(std::span<std::uint8_t>)> udp_reader(hal::posix::UdpPort& gcs) {
  return [&gcs](std::span<std::uint8_t> buf) -> std::size_t {
    const auto r = gcs.receive(buf.data(), buf.size());
    if (!r.ok()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      return 0;
    }
    return r.bytes;
  };
}
}  // namespace

TEST_CASE("the flight image speaks MAVLink to the ground station given with --gcs and obeys only signed commands") {
  hal::posix::UdpPort gcs;
  open_udp(gcs);
  ImageRun image("udp", "udp:127.0.0.1:" + std::to_string(gcs.local_port()));
  GroundStation& g = image.g;
  ml::Signer& signer = g.signer;
  std::uint8_t& seq = g.seq;
  int heartbeats = 0, attitudes = 0;
  std::vector<ml::CommandAck> acks;
  std::vector<std::string> texts;
  std::optional<ml::ParamValue> cells;
  bool sent = false;
  Exchange x;
  x.read = udp_reader(gcs);
  x.done = [&] { return acks.size() >= 2 && texts.size() >= 2 && cells; };
  x.on_frame = [&](const ml::Frame& f) {
    CHECK(f.auth == ml::Auth::verified);  // the image signs its telemetry with the key
    ml::CommandAck ack;
    ml::Statustext st;
    if (f.msgid == ml::Heartbeat::kId) ++heartbeats;
    if (f.msgid == ml::Attitude::kId) ++attitudes;
    if (ml::decode(f, ack)) acks.push_back(ack);
    if (ml::decode(f, st)) texts.emplace_back(st.text.data(), strnlen(st.text.data(), st.text.size()));
    ml::ParamValue pv;
    if (ml::decode(f, pv)) cells = pv;
  };
  x.after_read = [&] {
    if (!sent && heartbeats > 0) {
      sent = true;
      ml::Heartbeat hb;
      hb.type = firmware::mav::kTypeGcs;
      send(gcs, hb, nullptr, seq);
      ml::CommandLong start;
      start.command = firmware::mav::kCmdMissionStart;
      start.target_system = 1;
      send(gcs, start, &signer, seq);  // signed: handed to the flight (which has no mission and refuses: not now)
      ml::CommandLong land;
      land.command = firmware::mav::kCmdNavLand;
      land.target_system = 1;
      send(gcs, land, nullptr, seq);  // unsigned: denied
      ml::ParamRequestRead read;  // a ground station's start-up reads the parameters
      read.target_system = 1;
      read.param_index = -1;
      read.param_id = {'B', 'A', 'T', '_', 'C', 'E', 'L', 'L', 'S'};
      send(gcs, read, nullptr, seq);
    }
  };
  run(g.decoder, x);
  std::string err;
  const int rc = image.stop(err);
  INFO(err);
  CHECK(rc == 0);
  CHECK(heartbeats >= 1);
  CHECK(attitudes >= 1);
  REQUIRE(acks.size() == 2);
  // The unsigned land is denied at once; the start waits for the flight's answer, which refuses it.
  const ml::CommandAck& start_ack = acks[0].command == firmware::mav::kCmdMissionStart ? acks[0] : acks[1];
  const ml::CommandAck& land_ack = acks[0].command == firmware::mav::kCmdMissionStart ? acks[1] : acks[0];
  CHECK(start_ack.command == firmware::mav::kCmdMissionStart);
  CHECK(start_ack.result == firmware::mav::kResultTemporarilyRejected);
  CHECK(start_ack.result_param2 == static_cast<std::int32_t>(firmware::CommandDenial::not_now));
  CHECK(land_ack.command == firmware::mav::kCmdNavLand);
  CHECK(land_ack.result == firmware::mav::kResultDenied);
  REQUIRE(texts.size() >= 2);
  bool denied_text = false, refused_text = false;
  for (const auto& t : texts) {
    denied_text |= t == "cmd 21 denied: unsigned";
    refused_text |= t.rfind("refused: ", 0) == 0;
  }
  CHECK(denied_text);
  CHECK(refused_text);  // the flight's refusal of the start (no mission) came back as text
  CHECK(err.find("start refused") != std::string::npos);
  REQUIRE(cells);  // the vehicle description's values are the image's parameters
  CHECK(cells->param_value == static_cast<float>(firmware::builtin_vehicle().battery.cells));
}

TEST_CASE("two vehicles on one base-station network: the image speaks as its own system and answers only its own commands") {
  hal::posix::UdpPort gcs;
  open_udp(gcs);
  ImageRun image("system7", "udp:127.0.0.1:" + std::to_string(gcs.local_port()), {"--gcs-system-id", "7"});
  GroundStation& g = image.g;
  ml::Signer& signer = g.signer;
  std::uint8_t& seq = g.seq;
  int heartbeats = 0, from_other_systems = 0;
  std::vector<ml::CommandAck> acks;
  bool sent = false;
  Exchange x;
  x.read = udp_reader(gcs);
  x.limit = std::chrono::seconds(10);
  x.done = [&] { return !acks.empty(); };
  x.on_frame = [&](const ml::Frame& f) {
    if (f.system_id != 7) ++from_other_systems;
    if (f.msgid == ml::Heartbeat::kId) ++heartbeats;
    ml::CommandAck ack;
    if (ml::decode(f, ack)) acks.push_back(ack);
  };
  x.after_read = [&] {
    if (!sent && heartbeats > 0) {
      sent = true;
      ml::Heartbeat hb;
      hb.type = firmware::mav::kTypeGcs;
      send(gcs, hb, nullptr, seq);
      ml::CommandLong other;  // the other vehicle's (system 1): not this one's to answer
      other.command = firmware::mav::kCmdNavLand;
      other.target_system = 1;
      send(gcs, other, &signer, seq);
      ml::CommandLong mine;
      mine.command = firmware::mav::kCmdDoPauseContinue;
      mine.target_system = 7;
      send(gcs, mine, &signer, seq);
    }
  };
  run(g.decoder, x);
  std::string err;
  const int rc = image.stop(err);
  INFO(err);
  CHECK(rc == 0);
  CHECK(heartbeats >= 1);
  CHECK(from_other_systems == 0);
  REQUIRE(acks.size() == 1);  // only its own command was answered
  CHECK(acks[0].command == firmware::mav::kCmdDoPauseContinue);
  CHECK(err.find("as system 7") != std::string::npos);
}

TEST_CASE("the flight image refuses a signing key file group or others can read, before it starts") {
  const std::string key_path = write_key("open", 0644);
  const std::string log = temp_path("log_open");
  const int rc = wait_exit(spawn({"--no-realtime", "--no-devices", "--gcs", "udp:127.0.0.1:14550", "--gcs-key", key_path}, log));
  const std::string err = read_all(log);
  INFO(err);
  CHECK(rc == 2);
  CHECK(err.find("readable by group or others (mode 0644): chmod 600 it") != std::string::npos);
  CHECK(err.find("running") == std::string::npos);
  ::unlink(key_path.c_str());
  ::unlink(log.c_str());
}

TEST_CASE("the flight image speaks the same ground link over a serial radio given as --gcs serial:TTY:BAUD") {
  hal::posix::PtyPair radio;  // the ground station's radio: the master; the image opens the slave
  REQUIRE(radio.open() == 0);
  ImageRun image("serial", "serial:" + radio.path() + ":57600");
  GroundStation& g = image.g;
  ml::Signer& signer = g.signer;
  std::uint8_t& seq = g.seq;
  int heartbeats = 0, unverified = 0;
  std::vector<ml::CommandAck> acks;
  bool sent = false;
  Exchange x;
  x.read = [&radio](std::span<std::uint8_t> buf) -> std::size_t {
    const long n = radio.read_some(buf.data(), std::min<std::size_t>(buf.size(), 512), 20 * hal::kNsPerMs);
    return n > 0 ? static_cast<std::size_t>(n) : 0;
  };
  x.datagrams = false;  // a stream: no flush between reads
  x.done = [&] { return !acks.empty() && heartbeats >= 2; };
  x.on_frame = [&](const ml::Frame& f) {
    unverified += f.auth != ml::Auth::verified;
    ml::CommandAck ack;
    if (f.msgid == ml::Heartbeat::kId) ++heartbeats;
    if (ml::decode(f, ack)) acks.push_back(ack);
  };
  x.after_read = [&] {
    if (!sent && heartbeats > 0) {
      sent = true;
      std::array<std::uint8_t, 2 * ml::kMaxFrameBytes> out{};
      ml::FrameHeader h;
      h.system_id = 255;
      h.component_id = 190;
      ml::Heartbeat hb;
      hb.type = firmware::mav::kTypeGcs;
      h.seq = seq++;
      std::size_t k = ml::encode(hb, h, out.data(), ml::kMaxFrameBytes, nullptr);
      ml::CommandLong start;
      start.command = firmware::mav::kCmdMissionStart;
      start.target_system = 1;
      h.seq = seq++;
      k += ml::encode(start, h, out.data() + k, ml::kMaxFrameBytes, &signer);
      REQUIRE(radio.write_all(out.data(), k, 500 * hal::kNsPerMs));  // both frames in one burst of bytes
    }
  };
  run(g.decoder, x);
  std::string err;
  const int rc = image.stop(err);
  INFO(err);
  CHECK(rc == 0);
  CHECK(heartbeats >= 2);
  CHECK(unverified == 0);  // signed telemetry, as over udp
  REQUIRE(acks.size() == 1);
  CHECK(acks[0].command == firmware::mav::kCmdMissionStart);
  CHECK(acks[0].result == firmware::mav::kResultTemporarilyRejected);  // no mission loaded: not now
  CHECK(acks[0].result_param2 == static_cast<std::int32_t>(firmware::CommandDenial::not_now));
  CHECK(err.find("ground link serial on " + radio.path() + " at 57600 baud") != std::string::npos);
  CHECK(err.find("1 gcs heartbeats") != std::string::npos);
  CHECK(err.find("ground link serial: ") != std::string::npos);
}

TEST_CASE("the flight image refuses a --gcs serial without a path or with a bad rate, and --gcs-local-port with it") {
  const std::string log = temp_path("log_bad_serial");
  for (const char* bad : {"serial:", "serial:/dev/ttyS0:0"}) {
    const int rc = wait_exit(spawn({"--no-realtime", "--no-devices", "--gcs", bad}, log));
    const std::string err = read_all(log);
    INFO(bad << ": " << err);
    CHECK(rc == 2);
    CHECK(err.find("--gcs serial:TTY[:BAUD]: ") != std::string::npos);
  }
  const int rc = wait_exit(
      spawn({"--no-realtime", "--no-devices", "--gcs", "serial:/dev/ttyS0", "--gcs-local-port", "14551"}, log));
  CHECK(rc == 2);
  CHECK(read_all(log).find("--gcs-local-port") != std::string::npos);
  // A radio that is not there: the open fails and the image stops before the ground link runs (exit 1).
  const int rc2 = wait_exit(spawn({"--no-realtime", "--no-devices", "--gcs", "serial:/dev/mav-no-such-radio"}, log));
  const std::string err = read_all(log);
  INFO(err);
  CHECK(rc2 == 1);
  CHECK(err.find("--gcs serial:/dev/mav-no-such-radio: open failed") != std::string::npos);
  ::unlink(log.c_str());
}

TEST_CASE("the flight image refuses a --gcs that is not udp:A.B.C.D[:PORT]") {
  const std::string log = temp_path("log_bad");
  for (const char* bad : {"tcp:127.0.0.1:14550", "udp:localhost", "udp:1.2.3.4:0"}) {
    const int rc = wait_exit(spawn({"--no-realtime", "--no-devices", "--gcs", bad}, log));
    const std::string err = read_all(log);
    INFO(bad << ": " << err);
    CHECK(rc == 2);
    CHECK(err.find("--gcs needs udp:A.B.C.D[:PORT]") != std::string::npos);
  }
  ::unlink(log.c_str());
}

TEST_CASE("the flight image takes a signed mission upload into its control loop and downloads it back") {
  hal::posix::UdpPort gcs;
  open_udp(gcs);
  ImageRun image("mission", "udp:127.0.0.1:" + std::to_string(gcs.local_port()));
  GroundStation& g = image.g;
  ml::Signer& signer = g.signer;
  std::uint8_t& seq = g.seq;
  // Take-off to 1.5 m, W (4, 3, 2) and (8, 3, 2) in MAV_FRAME_LOCAL_NED, land.
  std::vector<ml::MissionItemInt> items(4);
  items[0].command = firmware::mav::kCmdNavTakeoff;
  items[0].z = -1.5f;
  items[1].command = items[2].command = firmware::mav::kCmdNavWaypoint;
  items[1].x = 40000;
  items[2].x = 80000;
  items[1].y = items[2].y = -30000;
  items[1].z = items[2].z = -2.0f;
  items[3].command = firmware::mav::kCmdNavLand;
  for (std::uint16_t i = 0; i < 4; ++i) {
    items[i].seq = i;
    items[i].frame = 1;
    items[i].target_system = 1;
    items[i].autocontinue = 1;
  }
  int ack = -1, downloaded = -1;
  bool started = false, listed = false;
  std::vector<std::string> texts;
  Exchange x;
  x.read = udp_reader(gcs);
  x.done = [&] { return downloaded >= 0; };
  x.on_frame = [&](const ml::Frame& f) {
    ml::MissionRequestInt q;
    ml::MissionAck a;
    ml::MissionCount c;
    ml::Statustext st;
    if (!started && f.msgid == ml::Heartbeat::kId) {
      started = true;
      ml::Heartbeat hb;
      hb.type = firmware::mav::kTypeGcs;
      send(gcs, hb, nullptr, seq);
      ml::MissionCount count;
      count.count = 4;
      count.target_system = 1;
      send(gcs, count, &signer, seq);
    }
    if (ml::decode(f, q) && q.seq < items.size()) send(gcs, items[q.seq], &signer, seq);
    if (ml::decode(f, a)) {
      ack = a.type;
      if (!listed) {
        listed = true;
        ml::MissionRequestList list;
        list.target_system = 1;
        send(gcs, list, nullptr, seq);
      }
    }
    if (ml::decode(f, c)) downloaded = c.count;
    if (ml::decode(f, st)) texts.emplace_back(st.text.data(), strnlen(st.text.data(), st.text.size()));
  };
  run(g.decoder, x);
  std::string err;
  const int rc = image.stop(err);
  INFO(err);
  CHECK(rc == 0);
  CHECK(ack == firmware::mav::kMissionAccepted);
  CHECK(downloaded == 4);
  bool accepted_text = false;
  for (const auto& t : texts) accepted_text |= t == "mission accepted: 2 waypoints";
  CHECK(accepted_text);
}
