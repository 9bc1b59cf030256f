# Runs demfe on SCENE into RUN_DIR and compares history.csv with EXPECTED (see compare_csv).
file(REMOVE_RECURSE ${RUN_DIR})
execute_process(COMMAND ${DEMFE} run ${SCENE} --output ${RUN_DIR}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "demfe run failed (${rc}):\n${out}\n${err}")
endif()
foreach(f history.csv summary.json particles.pvd scene.prm log.txt)
  if(NOT EXISTS ${RUN_DIR}/${f})
    message(FATAL_ERROR "run directory lacks ${f}")
  endif()
endforeach()
execute_process(COMMAND ${COMPARE} ${RUN_DIR}/history.csv ${EXPECTED} "${TOLERANCES}"
                RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "history differs from ${EXPECTED}:\n${err}")
endif()
# Optional second comparison: the oedometer's equilibrium points.
if(EXPECTED_STAGES)
  execute_process(COMMAND ${COMPARE} ${RUN_DIR}/stages.csv ${EXPECTED_STAGES} "${STAGE_TOLERANCES}"
                  RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "stages differ from ${EXPECTED_STAGES}:\n${err}")
  endif()
endif()
