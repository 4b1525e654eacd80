# payload: what the vehicle is flown for, the pose-tagged inspection images.
# Stands on hal core, hal/msg and hal/kit, beside drivers/, estimation/ and control/.
mav_subdirectories(catalog)
