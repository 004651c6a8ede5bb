# The solver tests that pass singular and indefinite matrices on purpose must print nothing:
# failures reach the caller as SolverError messages, so a CHOLMOD warning on stderr is a real one.
execute_process(COMMAND ${TEST_EXE} "[sparse],[block-lanczos],[craig-bampton]"
  RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err)
if(rc)
  message(FATAL_ERROR "the solver tests failed (${rc}); run them on their own to see why")
endif()
if(err MATCHES "CHOLMOD|cholmod")
  message(FATAL_ERROR "CHOLMOD wrote to stderr during the solver tests:\n${err}")
endif()
