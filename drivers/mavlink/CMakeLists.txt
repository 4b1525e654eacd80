# MAVLink v2 (and v1 on receive): the pure codec (framing, signing, messages; fuzzed).
mav_library(mav_mavlink_codec SOURCES sha256.cpp mavlink_codec.cpp mavlink_messages.cpp DEPS mav_kit)
