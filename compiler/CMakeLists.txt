# cesc — the CES -> C++20 compiler (a Clang 14 libtooling front end).
#   cesc_lex : the stages without Clang's AST, one per file (docs/compiler.md has the map): source
#              text, lexer pass (raw clang::Lexer), problock-call code generation, emitter (text +
#              source map); testable and fuzzable without a CompilerInstance, and quick to build.
#   cesc_lib : cesc_lex and the semantic pass (Clang AST, src/sema/: one check or rewrite per
#              file), translate(); no global state.
#   cesc     : the thin command-line driver (CLI11).
# LLVMConfig.cmake runs C compile checks (FFI, terminfo).
enable_language(C)
find_package(LLVM 14 REQUIRED CONFIG)
find_package(Clang REQUIRED CONFIG HINTS "${LLVM_INSTALL_PREFIX}/lib/cmake/clang")
find_package(CLI11 CONFIG REQUIRED)

# Clang's resource directory (builtin headers such as stddef.h) for the analysis parse.
set(CESC_CLANG_RESOURCE_DIR "${LLVM_LIBRARY_DIR}/clang/${LLVM_PACKAGE_VERSION}" CACHE PATH
    "Clang resource directory cesc uses when none is found next to the executable")

add_library(cesc_lex STATIC
  src/source.cpp
  src/lexpass.cpp
  src/problock_call.cpp
  src/emitter.cpp
)
target_include_directories(cesc_lex PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# LLVM and Clang are system headers: their warnings are not ours.
target_include_directories(cesc_lex SYSTEM PUBLIC ${LLVM_INCLUDE_DIRS} ${CLANG_INCLUDE_DIRS})
target_compile_definitions(cesc_lex PUBLIC ${LLVM_DEFINITIONS})
target_compile_options(cesc_lex PRIVATE -fno-rtti -Wall -Wextra)
target_link_libraries(cesc_lex PUBLIC clang-cpp LLVM)

add_library(cesc_lib STATIC
  src/sema/analyze.cpp
  src/sema/ces_types.cpp
  src/sema/problock_checks.cpp
  src/sema/lift.cpp
  src/sema/effects.cpp
  src/sema/train_rewrite.cpp
  src/sema/fa_names.cpp
  src/sema/replay_points.cpp
  src/sema/diagnostics.cpp
  src/translate.cpp
)
# src/sema/clang_ast.hpp keeps out GCC's middle-end warnings in Clang's headers, which -isystem
# does not.
target_link_libraries(cesc_lib PUBLIC cesc_lex)
# LLVM is built without RTTI; classes derived from Clang's need the same.
target_compile_options(cesc_lib PRIVATE -fno-rtti -Wall -Wextra)
target_compile_definitions(cesc_lib PRIVATE
  CESC_DEFAULT_RESOURCE_DIR="${CESC_CLANG_RESOURCE_DIR}"
  CESC_SOURCE_RUNTIME_INCLUDE="${PROJECT_SOURCE_DIR}/runtime/include"
  CESC_INSTALL_INCLUDE_REL="${CMAKE_INSTALL_INCLUDEDIR}"
  CESC_INSTALL_BIN_REL="${CMAKE_INSTALL_BINDIR}")
# (cesc_lex links the shared libclang-cpp and libLLVM: seconds, where the static component
# libraries take minutes.)

add_executable(cesc tools/cesc.cpp $<TARGET_OBJECTS:ces_atomic_file>)
add_executable(ces::cesc ALIAS cesc)
target_link_libraries(cesc PRIVATE cesc_lib CLI11::CLI11)
# The output file is written with the runtime's atomic-write helper (ces/atomic_file.hpp).
target_include_directories(cesc PRIVATE $<TARGET_PROPERTY:ces_atomic_file,INTERFACE_INCLUDE_DIRECTORIES>)
target_compile_options(cesc PRIVATE -Wall -Wextra)
# The installed cesc finds libclang-cpp and libLLVM where it was linked against them.
set_target_properties(cesc PROPERTIES EXPORT_NAME cesc INSTALL_RPATH_USE_LINK_PATH TRUE)

install(TARGETS cesc EXPORT CESTargets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${PROJECT_SOURCE_DIR}/cmake/CESCompiler.cmake DESTINATION ${CES_INSTALL_CMAKEDIR})

# add_ces_executable() for the project's own examples and tests.
include(${PROJECT_SOURCE_DIR}/cmake/CESCompiler.cmake)

# libFuzzer targets (CES_BUILD_FUZZERS, Clang only): compiler/fuzz, docs/reliability.md.
if(CES_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
