# The layer check fails on an upward include: a tree whose core/ includes the simulator's header
# and whose compiler includes a private runtime header must give both lines and exit 1.
# -DCHECK=scripts/check-layers.py -DPYTHON=/usr/bin/python3 -DWORK=dir
file(REMOVE_RECURSE "${WORK}")
file(WRITE "${WORK}/runtime/include/ces/sim.hpp" "#pragma once\n")
file(WRITE "${WORK}/runtime/include/ces/prob.hpp" "#pragma once\n")
file(WRITE "${WORK}/runtime/src/core/prob.cpp" "#include <ces/prob.hpp>\n#include <ces/sim.hpp>\n")
file(WRITE "${WORK}/runtime/src/kernels/random.hpp" "#pragma once\n")
file(WRITE "${WORK}/compiler/tools/cesc.cpp" "#include \"kernels/random.hpp\"\n")
execute_process(COMMAND "${PYTHON}" "${CHECK}" "${WORK}" RESULT_VARIABLE status
                OUTPUT_VARIABLE out ERROR_VARIABLE out)
if(NOT status EQUAL 1)
  message(FATAL_ERROR "the check passed a tree with upward includes (status ${status}):\n${out}")
endif()
foreach(expected
    "runtime/src/core/prob.cpp:2: core/ includes <ces/sim.hpp> of sim/localization, a higher layer"
    "compiler/tools/cesc.cpp:1: compiler/ includes the runtime's private header \"kernels/random.hpp\"")
  string(FIND "${out}" "${expected}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "missing: ${expected}\nthe check said:\n${out}")
  endif()
endforeach()
