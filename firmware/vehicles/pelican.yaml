# The vehicle description of the inspection MAV (AscTec Pelican): every fact
# of this airframe that the flight image, the simulator and the replay tools
# use. Read by firmware/vehicle_description.cpp, which checks every key: an
# unknown key, a missing one or a value out of range is refused, naming the
# key and its line. `inspection-mav --print-config` prints what was resolved.
#
# Frames: body x forward, y left, z up (DESIGN.md); cameras in the OpenCV
# frame (x right, y down, z forward). Metres, radians, seconds, volts.
# A mounting T_BS places the sensor's frame in the body frame: a point p in
# the sensor's frame is rotation * p + translation in the body frame.
#
# Nothing here is measured on our airframe yet: the scanner's and mirrors'
# geometry is the design's, the camera is EuRoC cam0's published calibration
# (the same MT9V034 sensor as the uEye 1226-LE), the command scaling is the
# CCNY asctec_mav_framework's. Measure and replace before trusting heights,
# images or commands (firmware/README.md).
name: pelican

# Hokuyo URG-04LX-UG01, SCIP 2.0. What the device itself is (1024 steps per
# turn, step 384 straight ahead, steps 44..725 measurable, 20-5600 mm) is
# checked against its PP reply by the driver (drivers/urg UrgModel); what is
# here is how this vehicle carries and uses it.
scanner:
  port: /dev/ttyACM0
  baud: 115200                    # CDC-ACM ignores it; a real UART would not
  T_BS:                           # level, facing forward, 5 cm above the body origin
    translation: [0.0, 0.0, 0.05]
    rotation: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
  steps: {first: 44, last: 725}   # requested with MD (device steps)
  range: {min: 0.02, max: 5.6}    # what a return may be [m]
  rate_hz: 10                     # one scan per turn (600 rpm)
  # The two mirrors at the ends of the field of view deflect their sectors
  # down to the floor (two height readings). Each mirror sits `distance` from
  # the scanner's centre on its sector's centre beam; every step of the
  # sector follows one ray from there along `direction` (body frame), and the
  # scanner reports distance + the length along that ray.
  mirror_a: {first: 44, last: 76, distance: 0.05, direction: [0, 0, -1]}     # right side
  mirror_b: {first: 692, last: 724, distance: 0.05, direction: [0, 0, -1]}   # left side

# The downward uEye 1226-LE (752x480 grey, global shutter), over V4L2.
camera:
  device: /dev/video0
  width: 752
  height: 480
  rate_hz: 20
  intrinsics: [458.654, 457.296, 367.215, 248.375]                    # fu, fv, cu, cv [px]
  distortion: [-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05]   # radial-tangential k1, k2, p1, p2
  T_BS:                           # looking down, image x to the vehicle's right
    translation: [0.06, -0.03, -0.08]
    rotation: [[0, -1, 0], [-1, 0, 0], [0, 0, -1]]

# The AscTec low-level processor: the serial link and how CTRL_INPUT's
# device units (drivers/asctec: sticks -2047..2047, thrust 0..4095) map to
# our setpoint. wire = sign * value * units; confirm every sign on the bench
# (props off) before the first flight.
autopilot:
  port: /dev/ttyS0
  baud: 57600
  # IMU_CALCDATA (103 bytes a frame) at 40 Hz, the slow packets every 20th
  # poll and the acknowledgements of 50 commands a second take ~80 % of
  # 57600 baud; at 50 Hz with 200 commands the LL's replies overran the line
  # and the samples fell further and further behind (drivers/README.md).
  poll_rate_hz: 40
  angle_units_per_rad: 2293.578         # roll and pitch (2047 = 51.1 degrees)
  yaw_rate_units_per_rad_s: 460.37235   # yaw rate (2047 = 255 degrees/s)
  thrust_units_at_full: 4095            # thrust 1.0 (full) on the wire
  signs: {roll: -1, pitch: 1, yaw_rate: 1}

# The flight battery: a 3S LiPo. Voltages are what LL_STATUS reports (loaded).
battery:
  cells: 3
  full_v: 12.6          # open-circuit, 100 %
  empty_v: 10.5         # open-circuit, 0 %
  low_v: 10.8           # the failsafe warns
  critical_v: 10.4      # the failsafe lands where it is
  capacity_ah: 6.0

# How the vehicle flies a ground station's buttons (the mission executive).
# An arm without a mission start idles the motors on the floor (armed_idle);
# they are stopped after armed_idle_timeout_s without a take-off (PX4's
# COM_DISARM_PRFLT, 10 s there too; 1..120, never "never"). A take-off
# without a height and without a loaded mission climbs to
# default_takeoff_height over where the vehicle stands (0.5..20 m: not
# below the executive's lowest take-off height; the fence still applies).
flight:
  armed_idle_timeout_s: 10
  default_takeoff_height: 1.5

# The hold's reference point: where W's origin (a corner of the hold, on its
# floor) is on the Earth; W's x points north, y west, z up. Ground stations
# place the vehicle on their map from it (GPS_GLOBAL_ORIGIN, HOME_POSITION),
# and mission items in global frames (a .plan drawn on QGroundControl's map,
# frames 0, 3 and 10) are projected on the hold through it. It belongs to the
# site, not the airframe: give the hold's own with --vehicle FILE. Here: a
# berth in the port of Hamburg (the floor 2 m above mean sea level).
reference:
  latitude_deg: 53.5402
  longitude_deg: 9.9686
  altitude_m: 2.0
