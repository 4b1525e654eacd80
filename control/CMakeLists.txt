# control: position control, mission executive, failsafe. Platform-free.
mav_subdirectories(position mission failsafe)
