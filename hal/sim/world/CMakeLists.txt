# The simulated world for hardware in the loop: the vehicle in its hold with
# every device behind its wire protocol (URG and AscTec on SerialLinks, the
# V4L2 camera, DroneCAN on a virtual bus) and the tracker's fixes, stepped in
# lockstep on a virtual clock under the real drivers.
mav_library(mav_sim_world SOURCES sim_world.cpp
  DEPS mav_sim_vehicle mav_sim_autopilot_sensors mav_sim_laser mav_sim_camera mav_sim_serial
       mav_emu_urg mav_emu_asctec mav_emu_camera mav_emu_dronecan mav_opencv)
