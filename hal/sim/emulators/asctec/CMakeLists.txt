# An AscTec low-level processor speaking its host serial protocol over a pseudo-terminal.
mav_library(mav_emu_asctec SOURCES asctec_emulator.cpp DEPS mav_emu_serial_device)
