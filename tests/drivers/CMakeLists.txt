mav_subdirectories(urg asctec ueye dronecan)
