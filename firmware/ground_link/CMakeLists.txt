# The vehicle's end of the MAVLink base-station link (issue 13), transport-agnostic.
mav_library(mav_ground_link SOURCES ground_link.cpp ground_link_mission.cpp ground_link_params.cpp key_file.cpp DEPS mav_mavlink_codec mav_control_mission mav_fusion mav_hal)
# Returns to a captured image planned over the image catalog (the image's --catalog with --gcs).
mav_library(mav_ground_link_revisit SOURCES catalog_revisits.cpp DEPS mav_ground_link mav_catalog_cli mav_catalog)
