# Writes OUT (a header defining DRAGDEM_GIT_DESCRIBE) with `git describe` of
# the source tree SRC, run at every build; the file is only rewritten when
# the text changes, so nothing recompiles without a new commit. No git or no
# repository: "unknown". --no-optional-locks: never takes the index lock of
# the working tree (others may be committing in it).
set(desc "unknown")
find_program(GIT_EXECUTABLE git)
if(GIT_EXECUTABLE)
  execute_process(COMMAND ${GIT_EXECUTABLE} --no-optional-locks -C ${SRC} describe --always --dirty --tags
    OUTPUT_VARIABLE out RESULT_VARIABLE rc ERROR_QUIET OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(rc EQUAL 0 AND NOT out STREQUAL "")
    set(desc "${out}")
  endif()
endif()
set(text "#pragma once\n#define DRAGDEM_GIT_DESCRIBE \"${desc}\"\n")
if(EXISTS ${OUT})
  file(READ ${OUT} old)
endif()
if(NOT "${old}" STREQUAL "${text}")
  file(WRITE ${OUT} "${text}")
endif()
