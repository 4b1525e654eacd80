# Simulation backends: the ground-camera renderer, the vehicle and hold, and
# byte-level device emulators that speak the devices' wire protocols.
mav_subdirectories(camera vehicle serial emulators laser world)
