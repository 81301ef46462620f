# The library speaks of its own options: no string in src/ or include/ names a command-line
# flag ("--model planar"); an error mentions the option (core/error.hpp) and the command line
# says it as its flag (apps/triax/cli_words.cpp). cmake -DROOT=source-dir -P no_cli_flags.cmake
#
# Two strings are let be, each for its reason: the word older calibration files hold for an
# initial still period that was given ("--init-static", read back as "given"), and the
# comments of the Kalibr file, which tell its reader the triax command that writes the noise.
set(allowed "s.initial_source == \"--init-static\"" "# --imu-models" "# triax allan --sensor")
file(GLOB_RECURSE sources ${ROOT}/src/*.cpp ${ROOT}/src/*.hpp ${ROOT}/include/*.hpp)
set(found "")
foreach(f ${sources})
  file(STRINGS ${f} lines REGEX "\"[^\"]*--[a-z]")
  foreach(line ${lines})
    # Comments are not messages: a line's own, or one after the code.
    string(STRIP "${line}" code)
    string(REGEX REPLACE "  // .*$" "" code "${code}")
    if(code MATCHES "^//" OR NOT code MATCHES "\"[^\"]*--[a-z]")
      continue()
    endif()
    set(ok FALSE)
    foreach(a ${allowed})
      string(FIND "${line}" "${a}" at)
      if(NOT at EQUAL -1)
        set(ok TRUE)
      endif()
    endforeach()
    if(NOT ok)
      file(RELATIVE_PATH rel ${ROOT} ${f})
      string(APPEND found "\n  ${rel}: ${code}")
    endif()
  endforeach()
endforeach()
if(found)
  message(FATAL_ERROR "library strings that name a command-line flag (mention the option instead):${found}")
endif()
message(STATUS "no library string names a command-line flag")
