# Writes OUTPUT, a header with the git revision of SOURCE_DIR (with "-modified" when the work
# tree has uncommitted changes), at every build; the file is left untouched when the revision is
# the same, so that nothing is recompiled then.
execute_process(COMMAND git describe --always --dirty=-modified --abbrev=12
                WORKING_DIRECTORY ${SOURCE_DIR}
                OUTPUT_VARIABLE revision OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT revision)
  set(revision "unknown")
endif()
set(content "#pragma once\n// Generated at build time by apps/git_revision.cmake.\n#define SANDBRIDGE_GIT_REVISION \"${revision}\"\n")
set(old "")
if(EXISTS ${OUTPUT})
  file(READ ${OUTPUT} old)
endif()
if(NOT old STREQUAL content)
  file(WRITE ${OUTPUT} "${content}")
endif()
