# The public headers of the library: the job API (app/), the readers (inputs/), the writers
# (results/) and version.hpp, with every smg header they include, transitively; the rest is
# internal (the solvers' kernels, OpenMP helpers, the CLI) and is not installed. Internal
# entry points of those folders are listed in SMG_INTERNAL_HEADERS.
set(SMG_INTERNAL_HEADERS smg/app/field_names.hpp smg/results/plotter.hpp smg/results/report_html.hpp)

# smg_public_headers(OUT): OUT = the public headers, relative to src/ ("smg/app/solve.hpp", …).
function(smg_public_headers out)
  file(GLOB roots RELATIVE ${CMAKE_SOURCE_DIR}/src CONFIGURE_DEPENDS
       ${CMAKE_SOURCE_DIR}/src/smg/app/*.hpp ${CMAKE_SOURCE_DIR}/src/smg/inputs/*.hpp
       ${CMAKE_SOURCE_DIR}/src/smg/results/*.hpp)
  list(APPEND roots smg/version.hpp)
  list(REMOVE_ITEM roots ${SMG_INTERNAL_HEADERS})
  set(seen "")
  set(queue ${roots})
  while(queue)
    list(POP_FRONT queue header)
    if(header IN_LIST seen)
      continue()
    endif()
    list(APPEND seen ${header})
    file(STRINGS ${CMAKE_SOURCE_DIR}/src/${header} includes REGEX "^#include \"smg/[^\"]+\"")
    foreach(line ${includes})
      string(REGEX REPLACE "^#include \"(smg/[^\"]+)\".*" "\\1" included "${line}")
      list(APPEND queue ${included})
    endforeach()
  endwhile()
  list(SORT seen)
  set(${out} ${seen} PARENT_SCOPE)
endfunction()
