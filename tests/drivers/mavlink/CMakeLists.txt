mav_test(test_mavlink_codec SOURCES sha256_test.cpp mavlink_codec_test.cpp mavlink_signing_test.cpp
         mavlink_messages_test.cpp mavlink_golden_test.cpp DEPS mav_mavlink_codec)
mav_test(test_mavlink_codec_alloc SOURCES mavlink_codec_alloc_test.cpp DEPS mav_mavlink_codec mav_test_allocation_counter)
# Seeds for the fuzzer: make_mavlink_corpus tests/drivers/mavlink/corpus
mav_executable(make_mavlink_corpus SOURCES make_mavlink_corpus.cpp DEPS mav_mavlink_codec)
mav_fuzzer(fuzz_mavlink_codec SOURCES fuzz_mavlink_codec.cpp DEPS mav_mavlink_codec)
mav_benchmark(mavlink_bench SOURCES mavlink_bench.cpp DEPS mav_mavlink_codec)
