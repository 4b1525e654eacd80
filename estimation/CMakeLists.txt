# estimation: platform-free estimators (no threads, no HAL devices).
mav_subdirectories(vo laser fusion evaluation loop)
