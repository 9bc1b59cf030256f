# Runs `demfe MODE SCENE EXTRA...` as a process (MODE `check` unless given, or `run` for input
# errors found while building the scene) and requires exit code 2 and one line on stderr
# matching REGEX.
if(NOT DEFINED MODE)
  set(MODE check)
endif()
separate_arguments(extra UNIX_COMMAND "${EXTRA}")
execute_process(COMMAND ${DEMFE} ${MODE} ${SCENE} ${extra}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 2)
  message(FATAL_ERROR "expected exit code 2, got ${rc}\n${out}\n${err}")
endif()
string(REGEX MATCHALL "\n" newlines "${err}")
list(LENGTH newlines n)
if(NOT n EQUAL 1)
  message(FATAL_ERROR "expected one line on stderr, got ${n}:\n${err}")
endif()
if(NOT err MATCHES "${REGEX}")
  message(FATAL_ERROR "stderr does not match '${REGEX}':\n${err}")
endif()
