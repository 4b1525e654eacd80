# Runs skip_exit_code_probe (PROBE, through EMULATOR when cross-compiled) with
# one test filter at a time and checks the exit status the skip rule promises:
# 0 when all passed, test_support::kSkipExitCode (4) when a case skipped and
# nothing failed, and never 0 or 4 when something failed.
function(expect filter want)
  execute_process(COMMAND ${EMULATOR} ${PROBE} ${filter} RESULT_VARIABLE rc OUTPUT_QUIET ERROR_QUIET)
  if(want STREQUAL "failure")
    if(rc EQUAL 0 OR rc EQUAL 4)
      message(FATAL_ERROR "'${filter}': exit status ${rc}, expected a failure (neither 0 nor 4)")
    endif()
  elseif(NOT rc EQUAL want)
    message(FATAL_ERROR "'${filter}': exit status ${rc}, expected ${want}")
  endif()
  message(STATUS "'${filter}': exit status ${rc}")
endfunction()
expect("[passes]" 0)
expect("[skips]" 4)
expect("[passes],[skips]" 4)
expect("[skips],[fails]" failure)
expect("[four_fail]" failure)
