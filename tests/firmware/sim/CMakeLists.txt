# The simulation image's wiring: the simulated sensors the fused flights see.
mav_test(test_firmware_sim_sensors SOURCES sim_sensors_test.cpp DEPS mav_sim_flight)
# Hardware in the loop: the flight image's topology flies the simulated world
# through its real drivers (a short mission, ~30 simulated seconds).
mav_test(test_hil_flight SOURCES hil_flight_test.cpp DEPS mav_hil_flight TIMEOUT 600
  ATOM_CASES "hil: a short mission flies*" "hil: same seed*" "hil: with the ground link in the loop*")

# Issue 11's tables, short: one seed of every row (nominal, wind, each
# single-source failure) through the real drivers with the camera, each
# judged against what its row expects (firmware/sim/hil_tables_main.cpp,
# rows(): the failsafe table's outcome, no wall contact, x-y error < 0.5 m).
# About 2-4 minutes on 2 cores; the full tables: scripts/flight-tables.
# tracker-lost is back since the camera's turns on the spot and the laser's
# chain were mended (session 7: 3 of 3, max x-y error 0.14-0.49 m).
if(TARGET hil_tables)
  add_test(NAME integration_hil_tables_short
           COMMAND hil_tables --short --jobs 2 --check
                   --rows nominal,wind,camera-black,floor-textureless,laser-unplugged,tracker-lost,autopilot-corrupt,battery-low
                   --csv ${CMAKE_CURRENT_BINARY_DIR}/hil_tables_short.csv)
  set_tests_properties(integration_hil_tables_short PROPERTIES TIMEOUT 600 LABELS integration PROCESSORS 2)
  add_dependencies(all_tests hil_tables)
endif()
# The flight plot (fly's and fly_sim's): what it clips it marks.
if(MAV_HAVE_IMGCODECS)
  mav_test(test_flight_plot SOURCES flight_plot_test.cpp ${PROJECT_SOURCE_DIR}/firmware/sim/flight_plot.cpp
           DEPS mav_sim_flight mav_opencv)
endif()
# The fly program's report: byte-identical flight.csv for a seed, the outcome's exit code.
# Host only, as the two programs below: see there.
if(NOT CMAKE_CROSSCOMPILING)
  mav_test(test_fly_report SOURCES fly_report_test.cpp DEPS mav_fly_report TIMEOUT 600)
endif()
# The image when the autopilot's serial link stops in flight.
mav_test(test_hil_autopilot_link SOURCES hil_autopilot_link_test.cpp DEPS mav_hil_flight TIMEOUT 300)
# Replay with mocked drivers: a short rendered dataset through the emulators into the topology.
if(TARGET mav_replay_hil AND TARGET render_sequence)
  mav_test(test_replay_hil SOURCES replay_hil_test.cpp DEPS mav_replay_hil mav_vo_replay mav_opencv TIMEOUT 300)
  target_compile_definitions(test_replay_hil PRIVATE MAV_RENDER_SEQUENCE="$<TARGET_FILE:render_sequence>")
  add_dependencies(test_replay_hil render_sequence)
endif()

# mav-sim-world, the world on real time with its devices on pseudo-terminals: arguments, links, truth.
if(NOT CMAKE_CROSSCOMPILING)
  add_test(NAME firmware_sim_world_main
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sim_world_main_test.sh $<TARGET_FILE:mav-sim-world>)
  set_tests_properties(firmware_sim_world_main PROPERTIES TIMEOUT 60)
  add_dependencies(all_tests mav-sim-world)
endif()
# Its own program: it replaces the global allocation functions.
mav_test(test_hil_alloc SOURCES hil_alloc_test.cpp DEPS mav_hil_flight mav_test_allocation_counter TIMEOUT 600)
# Host only: the captures' and revisits' HIL flights and fly's report. Under qemu they were 1210 s of
# the Atom stage's 2030 CPU seconds (CI, 2026-12-18: revisit 657, capture 421, fly_report 132) and prove
# nothing i686-specific that the Atom stage does not prove without them: the HIL flight itself runs
# there (test_hil_flight, test_hil_alloc), and the catalog, its SQLite, its crash safety and its capture
# worker (test_catalog, test_catalog_crash_safety, test_catalog_enqueue_alloc, test_capture_link).
if(NOT CMAKE_CROSSCOMPILING)
  # The captures of a HIL flight: the rendered frames with the pose at their exposure time, into the catalog.
  mav_test(test_hil_capture SOURCES hil_capture_test.cpp DEPS mav_hil_flight mav_catalog TIMEOUT 900)
  # A revisit: a picture, the mission back to it made from its row, flown; the footprints overlap.
  mav_test(test_hil_revisit SOURCES hil_revisit_test.cpp DEPS mav_hil_flight mav_catalog_cli mav_catalog TIMEOUT 900)
endif()
