# The layer include rules (toolchain/layers.cmake), proved by the compiler.
# Each probe is compiled (-fsyntax-only) with the include path a real library
# of the layer is built with, read from that target, so the tests follow the
# mechanism and not a copy of it:
# - a probe that breaks a rule passes only if the compiler reports exactly the
#   forbidden header as not found, and the same probe compiles when the whole
#   tree is on the path (so it fails for the rule and nothing else);
# - a probe that keeps the rules must compile;
# - every hal/msg header compiles with nothing of ours beside it but hal/time.hpp.
# The include path <library> is compiled with, as compiler arguments.
function(_mav_include_args out library)
  set(${out} "-I$<JOIN:$<TARGET_PROPERTY:${library},INCLUDE_DIRECTORIES>,$<SEMICOLON>-I>" PARENT_SCOPE)
endfunction()

# mav_layer_forbids(<layer> <library> <probe.cpp> <header it includes>)
function(mav_layer_forbids layer library probe header)
  set(src ${CMAKE_CURRENT_SOURCE_DIR}/${probe})
  get_filename_component(folder ${header} DIRECTORY)
  set(name "layer_rules: ${layer} cannot include ${folder}/")
  _mav_include_args(inc ${library})
  add_test(NAME "${name}" COMMAND ${CMAKE_CXX_COMPILER} -std=c++20 -fsyntax-only "${inc}" ${src} COMMAND_EXPAND_LISTS)
  string(REPLACE "." "[.]" re ${header})
  # GCC: "fatal error: <h>: No such file or directory"; clang: "'<h>' file not found".
  set_tests_properties("${name}" PROPERTIES LABELS layers TIMEOUT 60
    PASS_REGULAR_EXPRESSION "${re}: No such file;'${re}' file not found")
  add_test(NAME "layer_rules: the ${layer} probe for ${folder}/ compiles with the whole tree on the path"
    COMMAND ${CMAKE_CXX_COMPILER} -std=c++20 -fsyntax-only -I${PROJECT_SOURCE_DIR}
            "${inc}" ${src}
    COMMAND_EXPAND_LISTS)
  set_tests_properties("layer_rules: the ${layer} probe for ${folder}/ compiles with the whole tree on the path"
    PROPERTIES LABELS layers TIMEOUT 60)
endfunction()

# mav_layer_allows(<test name> <library> <probe.cpp>)
function(mav_layer_allows name library probe)
  _mav_include_args(inc ${library})
  add_test(NAME "layer_rules: ${name}" COMMAND ${CMAKE_CXX_COMPILER} -std=c++20 -fsyntax-only "${inc}"
           ${CMAKE_CURRENT_SOURCE_DIR}/${probe} COMMAND_EXPAND_LISTS)
  set_tests_properties("layer_rules: ${name}" PROPERTIES LABELS layers TIMEOUT 60)
endfunction()

mav_layer_forbids(estimation mav_estimation_loop estimation_includes_drivers.cpp drivers/urg/scip_codec.hpp)
mav_layer_forbids(estimation mav_estimation_loop estimation_includes_hal_backend.cpp hal/posix/monotonic_clock.hpp)
mav_layer_forbids(control mav_control_mission control_includes_estimation.cpp estimation/fusion/fusion_core.hpp)
mav_layer_forbids(payload mav_catalog payload_includes_estimation.cpp estimation/fusion/fusion_core.hpp)
mav_layer_forbids(drivers mav_urg drivers_includes_hal_sim.cpp hal/sim/emulators/urg/urg_emulator.hpp)
# The same libraries' include paths do let each layer reach what it may (so the
# probes above fail for the rule, not for a path that reaches nothing).
mav_layer_allows("estimation compiles with its own headers, hal/msg and hal core" mav_estimation_loop estimation_includes_msg.cpp)
mav_layer_allows("control compiles with its own headers, hal/msg and hal core" mav_control_mission control_includes_msg.cpp)
mav_layer_allows("payload compiles with its own headers, hal/msg, hal/kit and hal core" mav_catalog payload_includes_msg.cpp)
mav_layer_allows("drivers compile with their own headers, hal/msg and hal's interfaces" mav_urg drivers_includes_hal.cpp)

# hal/msg stands on hal/time.hpp alone (std and Eigen aside).
file(GLOB _msg_headers CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/hal/msg/*.hpp)
foreach(h IN LISTS _msg_headers)
  get_filename_component(base ${h} NAME_WE)
  set(src ${CMAKE_CURRENT_BINARY_DIR}/msg_${base}_probe.cpp)
  file(CONFIGURE OUTPUT ${src} CONTENT "#include \"hal/msg/${base}.hpp\"\n")
  set(name "layer_rules: hal/msg/${base}.hpp compiles with only hal/time.hpp beside it")
  add_test(NAME "${name}"
    COMMAND ${CMAKE_CXX_COMPILER} -std=c++20 -fsyntax-only -I${MAV_LAYER_ROOT_msg}
            "-I$<JOIN:$<TARGET_PROPERTY:Eigen3::Eigen,INTERFACE_INCLUDE_DIRECTORIES>,$<SEMICOLON>-I>" ${src}
    COMMAND_EXPAND_LISTS)
  set_tests_properties("${name}" PROPERTIES LABELS layers TIMEOUT 60)
endforeach()
