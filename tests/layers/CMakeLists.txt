# The runtime's layers (docs/runtime.md, "Layers"): includes point down, and nothing outside the
# runtime includes its private headers.
set(_ces_python /usr/bin/python3)
add_test(NAME "runtime: includes point down the layers"
         COMMAND ${_ces_python} ${PROJECT_SOURCE_DIR}/scripts/check-layers.py ${PROJECT_SOURCE_DIR})
add_test(NAME "runtime: the layer check fails on an upward include"
         COMMAND ${CMAKE_COMMAND} -DCHECK=${PROJECT_SOURCE_DIR}/scripts/check-layers.py
                 -DPYTHON=${_ces_python} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/upward_tree
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/upward_include.cmake)
