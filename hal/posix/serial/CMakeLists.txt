# hal::SerialPort over POSIX termios, and the pseudo-terminal pair that tests
# and the serial device emulators use.
mav_library(mav_hal_serial
  SOURCES
    posix_serial_port.cpp
    tty_baud.cpp
    pty_pair.cpp
  DEPS mav_hal)
