# Tests mirror the source tree: tests/hal tests hal/, and so on; support/
# holds code that test programs share.
mav_subdirectories(support toolchain hal drivers estimation control payload firmware integration docs)
