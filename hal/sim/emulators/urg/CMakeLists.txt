# A URG-04LX-UG01 speaking SCIP 2.0 over a pseudo-terminal.
mav_library(mav_emu_urg SOURCES urg_emulator.cpp DEPS mav_emu_serial_device)
