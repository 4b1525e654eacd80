mav_test(test_asctec_codec SOURCES asctec_codec_test.cpp asctec_emulator_roundtrip_test.cpp
         DEPS mav_asctec_codec mav_emu_asctec mav_hal_serial)
mav_test(test_asctec_link SOURCES asctec_link_test.cpp DEPS mav_asctec mav_emu_asctec mav_hal_serial)
# The link and the LL emulator in lockstep on a virtual clock (no thread, no pty), and its step's allocations.
mav_test(test_asctec_lockstep SOURCES asctec_lockstep_test.cpp DEPS mav_asctec mav_emu_asctec mav_sim_serial)
mav_test(test_asctec_lockstep_alloc SOURCES asctec_lockstep_alloc_test.cpp
         DEPS mav_asctec mav_emu_asctec mav_sim_serial mav_test_allocation_counter)
# Seeds for the fuzzer from the emulator's bytes: make_asctec_corpus tests/drivers/asctec/corpus
mav_executable(make_asctec_corpus SOURCES make_asctec_corpus.cpp DEPS mav_asctec_codec mav_emu_asctec mav_hal_serial)
mav_fuzzer(fuzz_asctec_codec SOURCES fuzz_asctec_codec.cpp DEPS mav_asctec_codec)
mav_benchmark(asctec_bench SOURCES asctec_bench.cpp DEPS mav_asctec mav_emu_asctec mav_hal_serial mav_sim_serial)
