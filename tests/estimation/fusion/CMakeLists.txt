mav_test(test_fusion
  SOURCES fusion_filter_test.cpp source_health_test.cpp fusion_core_test.cpp fusion_core_heights_test.cpp
          laser_front_end_test.cpp fusion_heading_test.cpp fusion_laser_weight_test.cpp
          fusion_publish_test.cpp
  DEPS mav_fusion
  TIMEOUT 900)  # about 5 min under qemu on a loaded 2-core machine: the laser ICP in soft-float SSE
