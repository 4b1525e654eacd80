# Mission: file formats (our JSON, QGroundControl .plan), validation and the
# executive state machine.
mav_library(mav_control_mission
  SOURCES mission.cpp mission_executive.cpp
  DEPS mav_control_position mav_control_failsafe mav_kit nlohmann_json::nlohmann_json)
