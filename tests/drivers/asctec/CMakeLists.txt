mav_test(test_asctec_codec SOURCES asctec_codec_test.cpp asctec_emulator_roundtrip_test.cpp
         DEPS mav_asctec_codec mav_emu_asctec mav_hal_serial)
mav_test(test_asctec_link SOURCES asctec_link_test.cpp DEPS mav_asctec mav_emu_asctec mav_hal_serial)
