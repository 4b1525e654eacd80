# An AscTec low-level processor speaking its host serial protocol over a pseudo-terminal.
mav_library(mav_emu_asctec SOURCES asctec_emulator.cpp DEPS mav_hal mav_hal_serial mav_sim_serial Threads::Threads)
