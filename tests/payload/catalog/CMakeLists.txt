# The worker hands slots between threads over SPSC rings: "lockfree" puts the
# program in the ThreadSanitizer run too (clean there: 24 cases).
mav_test(test_catalog SOURCES image_catalog_test.cpp floor_footprint_test.cpp hold_footprint_test.cpp catalog_queries_test.cpp
         capture_worker_test.cpp pose_history_test.cpp DEPS mav_catalog mav_sqlite3 LABELS lockfree)
# Forks writers and kills them (SIGKILL) at random points and at each step of a store.
mav_test(test_catalog_crash_safety SOURCES crash_safety_test.cpp DEPS mav_catalog TIMEOUT 600)
# A program of its own: the allocation counter replaces the global operator new.
mav_test(test_catalog_enqueue_alloc SOURCES capture_worker_alloc_test.cpp DEPS mav_catalog mav_test_allocation_counter)
# The report's PNG encoder against OpenCV's decoder (imgcodecs: the host build only).
if(MAV_HAVE_IMGCODECS)
  mav_test(test_catalog_png SOURCES png_test.cpp DEPS mav_catalog mav_opencv)
endif()
