# Replay backend: recorded or rendered datasets (EuRoC-style folders and the
# sFly text format), read into typed streams with file:line errors. No image
# codec here (the Atom build has none): frames are paths, loaded by the caller.
mav_library(mav_replay
  SOURCES
    text_table.cpp
    stream_reader.cpp
    interpolation.cpp
    angle_repair.cpp
    euroc.cpp
    sfly.cpp
    dataset.cpp
  DEPS Eigen3::Eigen mav_kit mav_kit_camera mav_yaml_cpp)
