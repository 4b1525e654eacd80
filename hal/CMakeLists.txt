# hal: the hardware abstraction layer. Depends on nothing of ours.
mav_library(mav_hal
  SOURCES
    rate_executive.cpp
    posix/realtime.cpp
    posix/monotonic_clock.cpp
  DEPS Threads::Threads)
