# Layer include rules: what each layer's code may #include, enforced by the
# compiler. A library of ours does not get the repository root as include
# path; it gets the include root of its layer, a folder under the build tree
# (build/<t>/layers/<layer>/) holding symbolic links to exactly the folders
# and files the layer may use. An #include of anything else is "No such file
# or directory". The layer is derived from the folder the library is declared
# in (mav_layer_of_folder), so a new library cannot leave it out; a folder
# that maps to no layer stops the configure step.
#
#   layer        folders               may include
#   msg          hal/msg               hal/time.hpp (and std, Eigen)
#   kit          hal/kit               hal/time.hpp, hal/kit
#   hal          hal/ (mav_hal)        hal core, hal interfaces, hal/msg, hal/kit, hal/posix
#   hal_posix    hal/posix/...         hal core, hal interfaces, hal/msg, hal/kit, hal/posix
#   hal_replay   hal/replay            hal core, hal/msg, hal/kit, hal/replay
#   hal_sim      hal/sim/...           hal core, hal interfaces, hal/msg, hal/kit, hal/posix, hal/replay, hal/sim
#   drivers      drivers/...           hal core, hal interfaces, hal/msg, hal/kit, drivers
#   estimation   estimation/...        hal core, hal/msg, hal/kit, estimation
#   control      control/...           hal core, hal/msg, hal/kit, control
#   payload      payload/...           hal core, hal/msg, hal/kit, payload
#   top          firmware/, tests/     everything (the source root itself)
# (hal core: the platform-free headers listed in MAV_HAL_CORE; hal interfaces:
# the device interfaces in MAV_HAL_INTERFACES; hal/kit: the small shared
# pieces every layer may use, once it exists.)
#
# The include roots are private to each target (they do not travel with a
# library to its users): a user sees what its own layer allows. Third-party
# include folders (Eigen, OpenCV, Catch2, nlohmann/json) come from their own
# targets, and generated headers from the target that generates them.
# tests/toolchain/layers proves the rules by compiling files that break them.
include_guard(GLOBAL)

# The platform-free core of hal: time, clocks, the rings and buffers, the
# executive. A header added here is a decision about the ground floor.
set(MAV_HAL_CORE
  hal/time.hpp hal/clock.hpp hal/virtual_clock.hpp hal/spsc_ring.hpp hal/triple_buffer.hpp
  hal/latency_histogram.hpp hal/rate_executive.hpp hal/lockstep_schedule.hpp)
# The device interfaces drivers are written against (backends in hal/posix, hal/sim).
set(MAV_HAL_INTERFACES hal/serial_port.hpp hal/can_bus.hpp hal/video_device.hpp hal/usb_bus.hpp hal/datagram_port.hpp)

# Entries that may be absent from a checkout (linked when present).
set(MAV_LAYER_OPTIONAL hal/kit)

set(MAV_LAYER_msg        hal/time.hpp hal/msg)
set(MAV_LAYER_kit        hal/time.hpp hal/kit)
set(MAV_LAYER_hal        ${MAV_HAL_CORE} ${MAV_HAL_INTERFACES} hal/msg hal/kit hal/posix)
set(MAV_LAYER_hal_posix  ${MAV_HAL_CORE} ${MAV_HAL_INTERFACES} hal/msg hal/kit hal/posix)
set(MAV_LAYER_hal_replay ${MAV_HAL_CORE} hal/msg hal/kit hal/replay)
set(MAV_LAYER_hal_sim    ${MAV_HAL_CORE} ${MAV_HAL_INTERFACES} hal/msg hal/kit hal/posix hal/replay hal/sim)
set(MAV_LAYER_drivers    ${MAV_HAL_CORE} ${MAV_HAL_INTERFACES} hal/msg hal/kit drivers)
set(MAV_LAYER_estimation ${MAV_HAL_CORE} hal/msg hal/kit estimation)
set(MAV_LAYER_control    ${MAV_HAL_CORE} hal/msg hal/kit control)
set(MAV_LAYER_payload    ${MAV_HAL_CORE} hal/msg hal/kit payload)
set(MAV_LAYERS msg kit hal hal_posix hal_replay hal_sim drivers estimation control payload top)

# Builds every layer's include root afresh at each configure (links only: the
# removal does not follow them into the source tree).
set(MAV_LAYER_ROOTS ${CMAKE_BINARY_DIR}/layers)
file(REMOVE_RECURSE ${MAV_LAYER_ROOTS})
foreach(_layer IN LISTS MAV_LAYERS)
  if(_layer STREQUAL "top")
    set(MAV_LAYER_ROOT_top ${PROJECT_SOURCE_DIR})
    continue()
  endif()
  set(_root ${MAV_LAYER_ROOTS}/${_layer})
  foreach(_path IN LISTS MAV_LAYER_${_layer})
    if(NOT EXISTS ${PROJECT_SOURCE_DIR}/${_path} AND _path IN_LIST MAV_LAYER_OPTIONAL)
      continue()
    elseif(NOT EXISTS ${PROJECT_SOURCE_DIR}/${_path})
      message(FATAL_ERROR "layer ${_layer}: ${_path} does not exist (toolchain/layers.cmake)")
    endif()
    get_filename_component(_parent ${_root}/${_path} DIRECTORY)
    file(MAKE_DIRECTORY ${_parent})
    file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${_path} ${_root}/${_path} SYMBOLIC)
  endforeach()
  set(MAV_LAYER_ROOT_${_layer} ${_root})
endforeach()

# mav_layer_of_folder(<out var> <source folder>): the layer of code declared there.
function(mav_layer_of_folder out dir)
  file(RELATIVE_PATH rel ${PROJECT_SOURCE_DIR} ${dir})
  if(rel MATCHES "^hal/msg(/|$)")
    set(layer msg)
  elseif(rel MATCHES "^hal/kit(/|$)")
    set(layer kit)
  elseif(rel MATCHES "^hal/posix(/|$)")
    set(layer hal_posix)
  elseif(rel MATCHES "^hal/replay(/|$)")
    set(layer hal_replay)
  elseif(rel MATCHES "^hal/sim(/|$)")
    set(layer hal_sim)
  elseif(rel STREQUAL "hal")
    set(layer hal)
  elseif(rel MATCHES "^(drivers|estimation|control|payload)(/|$)")
    set(layer ${CMAKE_MATCH_1})
  elseif(rel MATCHES "^(firmware|tests)(/|$)")
    set(layer top)
  else()
    message(FATAL_ERROR "${dir}: no layer for this folder; add it to toolchain/layers.cmake")
  endif()
  set(${out} ${layer} PARENT_SCOPE)
endfunction()

# mav_layer_include(<target>): gives the target its layer's include root
# (private), and records the layer in the target's MAV_LAYER property.
function(mav_layer_include target)
  mav_layer_of_folder(layer ${CMAKE_CURRENT_SOURCE_DIR})
  target_include_directories(${target} PRIVATE ${MAV_LAYER_ROOT_${layer}})
  set_target_properties(${target} PROPERTIES MAV_LAYER ${layer})
endfunction()
