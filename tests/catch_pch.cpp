// Compiles nothing of its own: its target (mav_catch_pch, toolchain/project.cmake)
// precompiles catch2/catch.hpp once per build tree, and every test program
// reuses that header instead of parsing it again.
