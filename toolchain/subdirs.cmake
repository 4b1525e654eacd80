# mav_subdirectories(a b c): add each listed folder that has a CMakeLists.txt,
# so a layer lists its parts once and a part lands when it is ready.
include_guard(GLOBAL)
function(mav_subdirectories)
  foreach(d ${ARGN})
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${d}/CMakeLists.txt)
      add_subdirectory(${d})
    endif()
  endforeach()
endfunction()
