// The semantic pass (private to cesc_lib): Clang parses the lexer pass's output in memory;
// src/sema/ holds its parts (sema/analyzer.hpp lists them).
#pragma once

#include <cesc/cesc.hpp>

#include <string>
#include <vector>

namespace cesc {

// What the semantic pass needs to know about one problock of the generated text.
struct BlockSite {
  std::string keyword;
  std::size_t keywordOrigin = 0; // .ces offsets of the header: [keyword, '{']
  std::size_t braceOrigin = 0;
  std::size_t closeOrigin = 0;
  std::size_t lambda = 0;                           // generated offsets
  std::size_t bodyBegin = 0;                        // the '{'
  std::size_t bodyEnd = 0;                          // the '}'
  std::vector<std::size_t> inputNames, outputNames; // generated offsets in inputs()/outputs()
  std::vector<std::string> inputText, outputText;
};

// An `if` with a probabilistic condition, to be wrapped in a problock: insert a prefix at
// `begin` and a suffix at `end` (.ces offsets).
struct Lift {
  std::size_t begin = 0;
  std::size_t end = 0;
  std::vector<std::string> inputs;  // prob<> variables it only reads
  std::vector<std::string> outputs; // prob<> variables it assigns
};

// Text to insert at a .ces offset (the name of a function approximator).
struct Insertion {
  std::size_t origin = 0;
  std::string text;
  std::size_t length = 0; // .ces bytes it replaces
};

struct SemaInput {
  const SourceText* source = nullptr;
  const Emitted* generated = nullptr;
  std::string virtualPath;       // absolute path of the in-memory C++ file
  std::vector<std::string> args; // compiler arguments (without the file)
  std::vector<BlockSite> blocks;
  std::string userMain; // the name the program's main was given (its loop gets the replay point)
};

struct SemaOutput {
  std::vector<Diagnostic> diagnostics;
  std::vector<Lift> lifts;
  std::vector<Insertion> insertions;
  bool recheck = false; // errors inside lifted statements were set aside: parse the lifted text
};

SemaOutput analyze(const SemaInput& in);

} // namespace cesc
