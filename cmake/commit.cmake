# Run at every build (the ejecta_commit target): writes the commit the build is made from to
# ${OUT}, touching it only when it changed, so a run's summary.json names the source it ran
# (read once at configure time, it went stale with every later commit). "-dirty" marks
# uncommitted changes in tracked files.
execute_process(COMMAND git rev-parse --short=12 HEAD WORKING_DIRECTORY ${SOURCE_DIR}
                OUTPUT_VARIABLE commit OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET
                RESULT_VARIABLE rc)
if(NOT rc EQUAL 0 OR NOT commit)
  set(commit "unknown")
else()
  execute_process(COMMAND git diff --quiet HEAD -- WORKING_DIRECTORY ${SOURCE_DIR}
                  RESULT_VARIABLE dirty ERROR_QUIET)
  if(NOT dirty EQUAL 0)
    string(APPEND commit "-dirty")
  endif()
endif()
set(text "// Generated at build time by cmake/commit.cmake: do not edit.\n#pragma once\nnamespace ejecta::build {\ninline constexpr const char* kCommit = \"${commit}\";\n}  // namespace ejecta::build\n")
if(EXISTS ${OUT})
  file(READ ${OUT} old)
endif()
if(NOT "${old}" STREQUAL "${text}")
  file(WRITE ${OUT} "${text}")
endif()
