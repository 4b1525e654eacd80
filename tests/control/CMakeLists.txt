mav_subdirectories(position mission failsafe)
