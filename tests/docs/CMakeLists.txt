# The READMEs' commands against the programs' --help (options, targets, verbs,
# files of the tree, ctest names): docs that drift from the code fail here.
if(NOT CMAKE_CROSSCOMPILING)
  add_test(NAME docs_readme_commands_are_what_the_programs_take
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/readme_commands_test.sh ${PROJECT_SOURCE_DIR}
                   ${CMAKE_BINARY_DIR}/bin ${CMAKE_BINARY_DIR})
  set_tests_properties(docs_readme_commands_are_what_the_programs_take PROPERTIES TIMEOUT 120)
  foreach(program inspection-mav fusion_replay vo_replay replay_hil fly fly_sim mav-catalog)
    if(TARGET ${program})
      add_dependencies(all_tests ${program})
    endif()
  endforeach()
endif()
