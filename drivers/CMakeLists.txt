# drivers: one folder per device, each a pure codec plus a driver over hal.
mav_subdirectories(urg asctec ueye dronecan mavlink)
