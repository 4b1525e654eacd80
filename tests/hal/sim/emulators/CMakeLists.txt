mav_subdirectories(urg asctec dronecan camera)
