# hal: the hardware abstraction layer. Depends on nothing of ours.
mav_library(mav_hal
  SOURCES
    rate_executive.cpp
    lockstep_schedule.cpp
    posix/monotonic_clock.cpp
    posix/realtime.cpp
  DEPS Threads::Threads)

# The kit every layer may use (angles, portable random numbers, Result/Error,
# the programs' command-line layer):
# it includes nothing of ours but hal/time.hpp.
mav_library(mav_kit
  SOURCES
    kit/random.cpp
    kit/result.cpp
    kit/command_line.cpp)

# Device interfaces and their backends (posix: the vehicle; sim: simulated
# devices and vehicle; replay: recorded datasets) add their own libraries.
mav_subdirectories(kit posix sim replay)
