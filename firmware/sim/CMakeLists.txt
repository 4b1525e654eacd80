# The simulation image: the control loop flying the simulated vehicle on a
# virtual clock. The library is the wiring (tests/integration use it); the
# program fly_sim writes the flight's CSV/TUM and, where imgcodecs exists, a
# PNG plot of the flown path against the plan.
# With SimFlightConfig::estimator = fusion the controller flies on the
# estimation loop, fed by the simulated sensors (sim_sensors: autopilot, baro,
# the URG in a hal/sim/laser cargo hold, the optical tracker).
# The simulated scanner, camera and battery from the vehicle description.
mav_library(mav_sim_description SOURCES sim_description.cpp
  DEPS mav_vehicle_description mav_asctec mav_sim_laser mav_sim_camera mav_sim_vehicle mav_emu_asctec)
mav_library(mav_sim_flight
  SOURCES sim_flight.cpp sim_sensors.cpp
  DEPS mav_control_mission mav_sim_vehicle mav_sim_autopilot_sensors mav_sim_laser mav_estimation_loop mav_vehicle_description mav_sim_description mav_asctec mav_hal mav_kit)

if(MAV_HAVE_IMGCODECS)
  mav_executable(fly_sim SOURCES fly_sim_main.cpp flight_plot.cpp DEPS mav_sim_flight mav_firmware_core mav_opencv)
endif()

# Hardware in the loop: the flight image's topology on the simulated world's
# devices, one lockstep schedule (hil_flight.hpp).
mav_library(mav_hil_flight SOURCES hil_flight.cpp DEPS mav_topology mav_sim_world mav_sim_description mav_ground_link)
# The report of such a flight (outcome and exit code, the CSVs, timing, summary).
mav_library(mav_fly_report SOURCES fly_report.cpp DEPS mav_hil_flight mav_catalog_cli mav_catalog)
# fly: the README's main command (scripts/fly): a mission in HIL, its report folder and plot.
if(MAV_HAVE_IMGCODECS)
  mav_executable(fly SOURCES fly_main.cpp flight_plot.cpp DEPS mav_fly_report mav_sim_flight mav_firmware_core mav_opencv)
endif()

# The flight tables of issue 11 (host only): every row and seed through
# fly_hil, a Markdown table and a CSV (scripts/flight-tables).
if(NOT CMAKE_CROSSCOMPILING)
  mav_executable(hil_tables SOURCES hil_tables_main.cpp DEPS mav_hil_flight)
  target_compile_definitions(hil_tables PRIVATE
    MAV_DEFAULT_MISSION="${PROJECT_SOURCE_DIR}/firmware/missions/hold_survey.json")
endif()

# Replay with mocked drivers: a dataset through the emulators into the topology (replay_hil.hpp).
if(TARGET mav_fusion_replay AND MAV_HAVE_IMGCODECS)
  mav_library(mav_replay_hil SOURCES replay_hil.cpp
    DEPS mav_topology mav_fusion_replay mav_emu_urg mav_emu_asctec mav_emu_camera mav_sim_serial mav_replay mav_evaluation mav_opencv)
  mav_executable(replay_hil SOURCES replay_hil_main.cpp DEPS mav_replay_hil mav_vo_replay mav_opencv)
endif()

# The simulated world on real time in its own process, each serial device on a
# pseudo-terminal, for the actual inspection-mav process to fly (scripts/fly-realtime).
if(NOT CMAKE_CROSSCOMPILING)
  mav_executable(mav-sim-world SOURCES sim_world_main.cpp
                 DEPS mav_hil_flight mav_sim_world mav_sim_pty_bridge mav_hal_serial mav_hal_udp mav_mavlink_codec
                      mav_ground_link)
endif()
