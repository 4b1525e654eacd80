# AscTec low-level processor link: the pure codec (fuzzed) and the driver.
mav_library(mav_asctec_codec SOURCES asctec_codec.cpp DEPS mav_hal mav_kit)
mav_library(mav_asctec SOURCES asctec_link.cpp DEPS mav_asctec_codec mav_hal Threads::Threads)
