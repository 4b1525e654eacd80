// The USB backend against a fake libusb and a fake sysfs tree: finding the
// scanner and the camera by id, their device nodes, resets (including a
// device that re-enumerates, vanishes or is not ours to open), and that every
// list and handle libusb gives out is given back.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <map>

#include "hal/posix/usb/libusb_usb_bus.hpp"
#include "tests/support/outcome.hpp"

using test_support::outcome;

namespace fs = std::filesystem;

namespace {

struct FakeDevice {
  std::uint16_t vid, pid;
  std::uint8_t bus, address;
  std::vector<std::uint8_t> ports;
  int open_error = LIBUSB_SUCCESS;
  int reset_result = LIBUSB_SUCCESS;
  int resets = 0;
};

// libusb_device and libusb_device_handle are opaque: the fake hands out
// pointers to its own records, cast, and casts them back.
class FakeLibusb final : public hal::posix::LibusbApi {
 public:
  std::vector<FakeDevice> devices;
  int init_error = LIBUSB_SUCCESS;
  int inits = 0, exits = 0, lists = 0, frees = 0, opens = 0, closes = 0;
  std::vector<libusb_device*> slots;

  int init(libusb_context** ctx) override {
    ++inits;
    *ctx = nullptr;
    return init_error;
  }
  void exit(libusb_context*) override { ++exits; }
  ssize_t get_device_list(libusb_context*, libusb_device*** list) override {
    ++lists;
    slots.clear();
    for (FakeDevice& d : devices) slots.push_back(reinterpret_cast<libusb_device*>(&d));
    slots.push_back(nullptr);
    *list = slots.data();
    return static_cast<ssize_t>(devices.size());
  }
  void free_device_list(libusb_device**, int unref) override {
    ++frees;
    CHECK(unref == 1);
  }
  static FakeDevice& dev(libusb_device* d) { return *reinterpret_cast<FakeDevice*>(d); }
  int get_device_descriptor(libusb_device* d, libusb_device_descriptor* desc) override {
    *desc = libusb_device_descriptor{};
    desc->idVendor = dev(d).vid;
    desc->idProduct = dev(d).pid;
    return LIBUSB_SUCCESS;
  }
  std::uint8_t get_bus_number(libusb_device* d) override { return dev(d).bus; }
  std::uint8_t get_device_address(libusb_device* d) override { return dev(d).address; }
  int get_port_numbers(libusb_device* d, std::uint8_t* n, int len) override {
    const auto& p = dev(d).ports;
    if (static_cast<int>(p.size()) > len) return LIBUSB_ERROR_OVERFLOW;
    std::copy(p.begin(), p.end(), n);
    return static_cast<int>(p.size());
  }
  int open(libusb_device* d, libusb_device_handle** h) override {
    if (dev(d).open_error != LIBUSB_SUCCESS) return dev(d).open_error;
    ++opens;
    *h = reinterpret_cast<libusb_device_handle*>(d);
    return LIBUSB_SUCCESS;
  }
  void close(libusb_device_handle*) override { ++closes; }
  int reset_device(libusb_device_handle* h) override {
    FakeDevice& d = *reinterpret_cast<FakeDevice*>(h);
    ++d.resets;
    return d.reset_result;
  }
};

// A fake /sys tree under a temporary folder.
struct FakeSysfs {
  fs::path root = fs::temp_directory_path() / ("mav-usb-test-" + std::to_string(::getpid()));
  FakeSysfs() {
    fs::remove_all(root);
    node("1-1.2:1.0", "tty", "ttyACM0");   // the URG: CDC-ACM control interface
    fs::create_directories(dir("1-1.2:1.1"));  // its data interface: no node
    node("1-3:1.0", "video4linux", "video1");  // the uEye
    fs::create_directories(dir("1-4:1.0"));    // a keyboard without nodes we map
    fs::create_directories(dir("1-1.2"));
    node("1-1.20:1.0", "tty", "ttyUSB9");      // a neighbour whose name starts the same
    // a usb-serial adapter (ftdi_sio) as the kernel lays it out: the port, then its tty
    fs::create_directories(dir("1-5:1.0") / "ttyUSB0" / "tty" / "ttyUSB0");
    fs::create_directories(dir("1-5:1.0") / "ttyUSB1");  // a port without its tty yet: no node
  }
  ~FakeSysfs() { fs::remove_all(root); }
  fs::path dir(const std::string& iface) const { return root / "bus" / "usb" / "devices" / iface; }
  void node(const std::string& iface, const std::string& cls, const std::string& name) {
    fs::create_directories(dir(iface) / cls / name);
  }
};

struct Rig {
  FakeLibusb usb;
  FakeSysfs sys;
  std::unique_ptr<hal::posix::LibusbUsbBus> bus;
  Rig() {
    usb.devices = {
        {hal::kHokuyoVendorId, hal::kUrg04lxProductId, 1, 7, {1, 2}},
        {hal::kIdsVendorId, 0x1221, 1, 9, {3}},
        {0x046D, 0xC31C, 1, 4, {4}},
        {0x0403, 0x6001, 1, 5, {5}},
    };
    bus = std::make_unique<hal::posix::LibusbUsbBus>(usb, hal::posix::SysfsNodeMapper(sys.root.string(), "/dev"));
  }
};

}  // namespace

TEST_CASE("find returns only devices with the vendor and product ids, with their kernel port names") {
  Rig r;
  std::vector<hal::UsbDevice> found;
  REQUIRE(outcome(r.bus->find(hal::kHokuyoVendorId, hal::kUrg04lxProductId, found)) == "ok");
  REQUIRE(found.size() == 1);
  CHECK(found[0].port_path == "1-1.2");
  CHECK(found[0].bus == 1);
  CHECK(found[0].address == 7);
  REQUIRE(outcome(r.bus->find(hal::kIdsVendorId, hal::kAnyProduct, found)) == "ok");
  REQUIRE(found.size() == 1);
  CHECK(found[0].product_id == 0x1221);
  CHECK(found[0].port_path == "1-3");
  REQUIRE(outcome(r.bus->find(hal::kIdsVendorId, 0x1000, found)) == "ok");
  CHECK(found.empty());
  CHECK(r.usb.inits == 1);  // initialised once, on first use
  CHECK(r.usb.frees == r.usb.lists);
}

TEST_CASE("the scanner maps to its ttyACM node and the camera to its video node, from sysfs") {
  Rig r;
  std::vector<hal::UsbDevice> found;
  std::vector<std::string> nodes;
  REQUIRE(outcome(r.bus->find(hal::kHokuyoVendorId, hal::kUrg04lxProductId, found)) == "ok");
  REQUIRE(outcome(r.bus->device_nodes(found.at(0), nodes)) == "ok");
  CHECK(nodes == std::vector<std::string>{"/dev/ttyACM0"});  // not 1-1.20's ttyUSB9
  REQUIRE(outcome(r.bus->find(hal::kIdsVendorId, hal::kAnyProduct, found)) == "ok");
  REQUIRE(outcome(r.bus->device_nodes(found.at(0), nodes)) == "ok");
  CHECK(nodes == std::vector<std::string>{"/dev/video1"});
  REQUIRE(outcome(r.bus->find(0x046D, hal::kAnyProduct, found)) == "ok");
  CHECK(outcome(r.bus->device_nodes(found.at(0), nodes)) == "not found");
  CHECK(nodes.empty());
}

TEST_CASE("a usb-serial adapter maps to the ttyUSB node under its port, not to a port without a tty") {
  Rig r;
  std::vector<hal::UsbDevice> found;
  std::vector<std::string> nodes;
  REQUIRE(outcome(r.bus->find(0x0403, 0x6001, found)) == "ok");
  REQUIRE(found.size() == 1);
  REQUIRE(outcome(r.bus->device_nodes(found.at(0), nodes)) == "ok");
  CHECK(nodes == std::vector<std::string>{"/dev/ttyUSB0"});
}

TEST_CASE("a sysfs root that does not exist maps to no nodes") {
  hal::posix::SysfsNodeMapper m("/nonexistent-sysfs-root");
  CHECK(m.nodes("1-1").empty());
}

TEST_CASE("reset opens the device, resets it and closes it - re-enumeration counts as success") {
  Rig r;
  std::vector<hal::UsbDevice> found;
  REQUIRE(outcome(r.bus->find(hal::kHokuyoVendorId, hal::kUrg04lxProductId, found)) == "ok");
  CHECK(outcome(r.bus->reset(found.at(0))) == "ok");
  CHECK(r.usb.devices[0].resets == 1);
  CHECK(r.usb.devices[1].resets == 0);
  r.usb.devices[0].reset_result = LIBUSB_ERROR_NOT_FOUND;
  CHECK(outcome(r.bus->reset(found.at(0))) == "ok");
  r.usb.devices[0].reset_result = LIBUSB_ERROR_IO;
  CHECK(outcome(r.bus->reset(found.at(0))) == "i/o error");
  CHECK(r.usb.opens == 3);
  CHECK(r.usb.closes == r.usb.opens);
  CHECK(r.usb.frees == r.usb.lists);
}

TEST_CASE("reset of a device that vanished or is not ours to open says so") {
  Rig r;
  std::vector<hal::UsbDevice> found;
  REQUIRE(outcome(r.bus->find(hal::kIdsVendorId, hal::kAnyProduct, found)) == "ok");
  const hal::UsbDevice camera = found.at(0);
  r.usb.devices[1].open_error = LIBUSB_ERROR_ACCESS;
  const hal::kit::Status refused = r.bus->reset(camera);
  CHECK(outcome(refused) == "i/o error");
  CHECK(refused.error().view() == "usb " + camera.port_path + " (bus " + std::to_string(camera.bus) + " address " +
                                      std::to_string(camera.address) + "): libusb_open: LIBUSB_ERROR_ACCESS (-3)");
  r.usb.devices.erase(r.usb.devices.begin() + 1);  // unplugged
  const hal::kit::Status gone = r.bus->reset(camera);
  CHECK(outcome(gone) == "unavailable");
  CHECK(gone.error().reason() == "not on the bus");
  CHECK(r.usb.closes == r.usb.opens);
  CHECK(r.usb.frees == r.usb.lists);
}

TEST_CASE("a libusb that cannot start reports the error and is retried on the next call") {
  Rig r;
  r.usb.init_error = LIBUSB_ERROR_NO_MEM;
  std::vector<hal::UsbDevice> found;
  CHECK(outcome(r.bus->find(hal::kIdsVendorId, hal::kAnyProduct, found)) == "i/o error");
  r.usb.init_error = LIBUSB_SUCCESS;
  CHECK(outcome(r.bus->find(hal::kIdsVendorId, hal::kAnyProduct, found)) == "ok");
  CHECK(found.size() == 1);
  CHECK(r.usb.inits == 2);
  r.bus.reset();
  CHECK(r.usb.exits == 1);
}
