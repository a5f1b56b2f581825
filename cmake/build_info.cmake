# Writes smg_build_info.hpp (the version and the git revision) into OUT_DIR, touching it only
# when its text changes, so that a new commit rebuilds just version.cpp. Run at every build.
execute_process(COMMAND git -C "${SOURCE_DIR}" rev-parse --short=12 HEAD
                OUTPUT_VARIABLE SMG_GIT_REVISION OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  set(SMG_GIT_REVISION "")
else()
  execute_process(COMMAND git -C "${SOURCE_DIR}" status --porcelain --untracked-files=no
                  OUTPUT_VARIABLE dirty OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(dirty)
    string(APPEND SMG_GIT_REVISION "-dirty")
  endif()
endif()
set(PROJECT_VERSION "${VERSION}")
configure_file("${SOURCE_DIR}/cmake/smg_build_info.hpp.in" "${OUT_DIR}/smg_build_info.hpp.tmp" @ONLY)
file(COPY_FILE "${OUT_DIR}/smg_build_info.hpp.tmp" "${OUT_DIR}/smg_build_info.hpp" ONLY_IF_DIFFERENT)
