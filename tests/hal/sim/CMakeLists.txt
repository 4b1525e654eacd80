mav_subdirectories(camera vehicle serial emulators laser world)
