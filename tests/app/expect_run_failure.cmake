# Runs `demfe run SCENE --output RUN_DIR EXTRA...` and requires exit code 1 (a run failure, such
# as a stability guard), stderr matching REGEX, and summary.json with status "failed".
separate_arguments(extra UNIX_COMMAND "${EXTRA}")
file(REMOVE_RECURSE ${RUN_DIR})
execute_process(COMMAND ${DEMFE} run ${SCENE} --output ${RUN_DIR} ${extra}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 1)
  message(FATAL_ERROR "expected exit code 1, got ${rc}\n${err}")
endif()
if(NOT err MATCHES "${REGEX}")
  message(FATAL_ERROR "stderr does not match '${REGEX}':\n${err}")
endif()
file(READ ${RUN_DIR}/summary.json summary)
if(NOT summary MATCHES "\"status\": \"failed\"")
  message(FATAL_ERROR "summary.json does not say failed:\n${summary}")
endif()
