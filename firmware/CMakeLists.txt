# firmware: wiring only. Which components, on which HAL, at which rates.
execute_process(COMMAND git -C ${PROJECT_SOURCE_DIR} describe --always --dirty --tags
                OUTPUT_VARIABLE MAV_GIT_REVISION OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT MAV_GIT_REVISION)
  set(MAV_GIT_REVISION unknown)
endif()
configure_file(build_info.hpp.in ${CMAKE_BINARY_DIR}/generated/firmware/build_info.hpp @ONLY)

mav_library(mav_firmware_core SOURCES loop_thread.cpp DEPS mav_hal)
target_include_directories(mav_firmware_core PUBLIC ${CMAKE_BINARY_DIR}/generated)

# The flight image. On the Atom target it is one static ELF (see toolchain/atom-i686.cmake).
# The vehicle description (firmware/vehicles/pelican.yaml), read with yaml-cpp,
# and compiled in as the default of every program.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/vehicles/pelican.yaml MAV_VEHICLE_YAML)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/vehicles/pelican.yaml)
configure_file(vehicles/builtin_vehicle.cpp.in ${CMAKE_BINARY_DIR}/generated/firmware/builtin_vehicle.cpp @ONLY)
mav_library(mav_vehicle_description
  SOURCES vehicle_description.cpp ${CMAKE_BINARY_DIR}/generated/firmware/builtin_vehicle.cpp
  DEPS mav_urg mav_asctec mav_fusion mav_replay mav_yaml_cpp)
# The running system, the same in every world (firmware/topology.hpp): the
# rings, drivers, loops and the control loop's flight step.
mav_library(mav_topology SOURCES topology.cpp flight_control.cpp device_watch.cpp capture_link.cpp
  DEPS mav_firmware_core mav_vehicle_description mav_estimation_loop mav_ground_camera_worker mav_asctec mav_urg
       mav_ueye mav_dronecan mav_hal_video mav_control_mission mav_control_position mav_catalog mav_hal)
mav_executable(inspection-mav SOURCES onboard_main.cpp
  DEPS mav_topology mav_hal_serial mav_hal_video mav_hal_can mav_hal_udp mav_ground_link mav_ground_link_revisit mav_replay mav_control_mission)
# The in-guest check of the flashed image (scripts/image --check): the posix
# backends and their drivers against real kernel drivers (vcan, vivid, usbfs).
mav_executable(mav-hw-check SOURCES hw_check_main.cpp
  DEPS mav_hal_can mav_hal_video mav_dronecan mav_ueye mav_emu_dronecan mav_estimation_loop mav_hal_usb mav_hal mav_kit)

# Workstation programs (replay, rendering) and the simulation image.
mav_subdirectories(tools sim ground_link)
