# Tests mirror the source tree: tests/hal tests hal/, and so on.
mav_subdirectories(toolchain hal drivers estimation control firmware integration)
