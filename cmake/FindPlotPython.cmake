# Finds a Python 3 interpreter that can import matplotlib (Debian's python3-matplotlib
# lives under /usr/bin/python3, which may not be the first python3 on PATH).
# Sets TANGLE_PLOT_PYTHON (empty when none is found: plots are then skipped with a warning).
set(TANGLE_PLOT_PYTHON "" CACHE STRING "Python interpreter used to draw PNG plots")
if(NOT TANGLE_PLOT_PYTHON)
  foreach(_py /usr/bin/python3 python3)
    find_program(_tangle_py NAMES ${_py} NO_CACHE)
    if(_tangle_py)
      execute_process(COMMAND ${_tangle_py} -c "import matplotlib"
        RESULT_VARIABLE _rc OUTPUT_QUIET ERROR_QUIET)
      if(_rc EQUAL 0)
        set(TANGLE_PLOT_PYTHON ${_tangle_py} CACHE STRING "Python interpreter used to draw PNG plots" FORCE)
        break()
      endif()
    endif()
    unset(_tangle_py)
  endforeach()
endif()
if(TANGLE_PLOT_PYTHON)
  message(STATUS "Plots drawn with ${TANGLE_PLOT_PYTHON}")
else()
  message(WARNING "No python3 with matplotlib: PNG plots will be skipped")
endif()
