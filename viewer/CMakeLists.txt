# ces-view (docs/debugging.md, "Looking at a run: ces-view"): a trace as a static web page. A
# Node command-line tool (bin/, lib/: Node's standard library only) and the page's bundle
# (src/: uPlot and the page's code, bundled by esbuild into dist/app.js and dist/app.css). The
# npm packages come from package-lock.json through `npm ci` in the build tree; nothing is
# fetched when the page is opened. Built only when node and npm are found.
find_program(CES_NODE node)
find_program(CES_NPM npm)
if(NOT CES_NODE OR NOT CES_NPM)
  message(STATUS "ces-view: node or npm not found, the viewer is not built (scripts/install-deps.sh)")
  return()
endif()

set(_src ${CMAKE_CURRENT_SOURCE_DIR})
set(_bin ${CMAKE_CURRENT_BINARY_DIR})
set(CES_VIEW_NODE_MODULES ${_bin}/node_modules CACHE INTERNAL "the viewer's npm packages")
add_custom_command(
  OUTPUT ${_bin}/npm-ci.stamp
  COMMAND ${CMAKE_COMMAND} -E copy ${_src}/package.json ${_src}/package-lock.json ${_bin}
  COMMAND ${CES_NPM} ci --no-audit --no-fund --loglevel=error
  COMMAND ${CMAKE_COMMAND} -E touch ${_bin}/npm-ci.stamp
  WORKING_DIRECTORY ${_bin}
  DEPENDS ${_src}/package.json ${_src}/package-lock.json
  COMMENT "ces-view: npm ci")
add_custom_command(
  OUTPUT ${_bin}/dist/app.js ${_bin}/dist/app.css
  COMMAND ${CMAKE_COMMAND} -E env NODE_PATH=${_bin}/node_modules ${CES_NODE} ${_src}/build.js ${_bin}/dist
  DEPENDS ${_bin}/npm-ci.stamp ${_src}/build.js ${_src}/src/app.js ${_src}/src/map_view.js
          ${_src}/src/style.css
  COMMENT "ces-view: bundling the page")
add_custom_target(ces_view ALL DEPENDS ${_bin}/dist/app.js ${_bin}/dist/app.css)

# In the build tree: build/viewer/ces-view runs the sources with the bundle built here.
file(GENERATE OUTPUT ${_bin}/ces-view CONTENT
"#!/bin/sh
CES_VIEW_ASSETS='${_bin}/dist' exec '${CES_NODE}' '${_src}/bin/ces-view.js' \"$@\"
" FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
set(CES_VIEW_COMMAND ${_bin}/ces-view CACHE INTERNAL "ces-view in the build tree")

# Installed: share/ces/viewer/{bin,lib,dist} and bin/ces-view.
set(_share ${CMAKE_INSTALL_DATADIR}/ces/viewer)
install(DIRECTORY ${_src}/bin ${_src}/lib DESTINATION ${_share} USE_SOURCE_PERMISSIONS)
install(FILES ${_bin}/dist/app.js ${_bin}/dist/app.css DESTINATION ${_share}/dist)
# The wrapper finds the files relative to itself, so a relocated prefix works.
file(RELATIVE_PATH _rel ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_DATADIR}/ces/viewer/bin/ces-view.js)
file(GENERATE OUTPUT ${_bin}/ces-view.installed CONTENT
"#!/bin/sh
here=$(dirname \"$(readlink -f \"$0\")\")
exec '${CES_NODE}' \"$here/${_rel}\" \"$@\"
")
install(PROGRAMS ${_bin}/ces-view.installed DESTINATION ${CMAKE_INSTALL_BINDIR} RENAME ces-view)
