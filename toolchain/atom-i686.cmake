# Toolchain of the flight image: Intel Atom N270-class board (Bonnell core),
# 32-bit, fully static. -mfpmath=sse keeps x87 excess precision out, so the
# target computes the same floating-point results as the host.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR i686)
set(CMAKE_C_COMPILER i686-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER i686-linux-gnu-g++)
set(CMAKE_C_FLAGS_INIT "-march=bonnell -mfpmath=sse")
set(CMAKE_CXX_FLAGS_INIT "-march=bonnell -mfpmath=sse")
set(CMAKE_EXE_LINKER_FLAGS_INIT "-static")
set(CMAKE_FIND_ROOT_PATH /usr/i686-linux-gnu)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
# Tests and tools built for the Atom run here under qemu's Atom model.
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-i386-static -cpu n270)
