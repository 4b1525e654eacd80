# hal: the hardware abstraction layer. Depends on nothing of ours.
mav_library(mav_hal
  SOURCES
    rate_executive.cpp
    lockstep_schedule.cpp
    posix/monotonic_clock.cpp
    posix/realtime.cpp
  DEPS Threads::Threads)

# Device interfaces and their backends (posix: the vehicle; sim: simulated
# devices and vehicle; replay: recorded datasets) add their own libraries.
mav_subdirectories(posix sim replay)
