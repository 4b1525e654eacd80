mav_subdirectories(vo laser fusion evaluation loop)
