mav_test(test_urg_codec SOURCES scip_codec_test.cpp scan_clock_test.cpp DEPS mav_urg_codec)
