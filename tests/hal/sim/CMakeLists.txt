mav_subdirectories(camera vehicle emulators laser)
