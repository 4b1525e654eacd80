# Workstation tools: rendering the ground-camera sequences and replaying the
# visual odometer over datasets. Host only (they read and write image files).
if(TARGET mav_vo)
  # The replay itself (no image codec): shared by vo_replay and the end-to-end test,
  # and by the ground-camera worker's test on both targets (tests/estimation/loop).
  mav_library(mav_vo_replay SOURCES vo_replay_run.cpp DEPS mav_vo mav_replay mav_evaluation mav_vehicle_description nlohmann_json::nlohmann_json)
  # The whole estimation loop over a dataset, sources on and off. Host only, like
  # fusion_replay and replay_hil that link it: no i686 program does.
  if(NOT CMAKE_CROSSCOMPILING)
    mav_library(mav_fusion_replay SOURCES fusion_replay_run.cpp
      DEPS mav_estimation_loop mav_vo_input mav_vehicle_description mav_replay mav_evaluation mav_kit nlohmann_json::nlohmann_json)
  endif()
endif()
if(MAV_HAVE_IMGCODECS)
  mav_executable(render_sequence SOURCES render_sequence.cpp DEPS mav_sim_camera mav_sim_laser mav_sim_description mav_replay mav_opencv nlohmann_json::nlohmann_json)
  if(TARGET mav_vo_replay)
    mav_executable(vo_replay SOURCES vo_replay.cpp DEPS mav_vo_replay mav_opencv)
    mav_executable(fusion_replay SOURCES fusion_replay.cpp DEPS mav_fusion_replay mav_vo_replay mav_opencv)
  endif()
endif()
# The URG and AscTec emulators on host pseudo-terminals for a flight image that runs
# elsewhere (the booted disk image in qemu: scripts/image --check). Host only.
if(NOT CMAKE_CROSSCOMPILING)
  mav_executable(mav-device-emulators SOURCES device_emulators.cpp
    DEPS mav_emu_urg mav_emu_asctec mav_vehicle_description mav_kit)
endif()
# The image catalog's lister and queries (payload/catalog), on the workstation and the vehicle.
mav_library(mav_catalog_cli SOURCES catalog_cli.cpp revisit.cpp survey_report.cpp
  DEPS mav_catalog mav_vehicle_description mav_control_mission nlohmann_json::nlohmann_json)
mav_executable(mav-catalog SOURCES mav_catalog.cpp DEPS mav_catalog_cli)
