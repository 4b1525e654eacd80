mav_test(test_urg_codec SOURCES scip_codec_test.cpp scan_clock_test.cpp scip_emulator_roundtrip_test.cpp
         DEPS mav_urg_codec mav_emu_urg)
mav_test(test_urg_driver SOURCES urg_driver_test.cpp DEPS mav_urg mav_emu_urg mav_hal_serial)
# The driver and its emulator in lockstep on a virtual clock (no thread, no pty), and its step's allocations.
mav_test(test_urg_lockstep SOURCES urg_lockstep_test.cpp DEPS mav_urg mav_emu_urg mav_sim_serial)
mav_test(test_urg_lockstep_alloc SOURCES urg_lockstep_alloc_test.cpp
         DEPS mav_urg mav_emu_urg mav_sim_serial mav_test_allocation_counter)
# Seeds for the fuzzer from the emulator's bytes: make_scip_corpus tests/drivers/urg/corpus
mav_executable(make_scip_corpus SOURCES make_scip_corpus.cpp DEPS mav_emu_urg mav_hal_serial)
mav_fuzzer(fuzz_scip_codec SOURCES fuzz_scip_codec.cpp DEPS mav_urg_codec)
mav_benchmark(urg_bench SOURCES urg_bench.cpp DEPS mav_urg mav_emu_urg mav_hal_serial mav_sim_serial)
