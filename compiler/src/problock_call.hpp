// Code generation of a problock call (private to cesc_lib): the one place that spells the C++
// a problock header becomes, for the lexer pass's problocks and the semantic pass's lifts alike.
//
//   ::ces::KEYWORD(::ces::inputs(IN, ...), ::ces::outputs(OUT, ...),
//                  [&](::ces::base_t<decltype(IN)>& IN, ..., ::ces::base_t<decltype(OUT)>& OUT)
//
// followed by one space; the caller appends the body's '{' (and, after the body, "});").
#pragma once

#include <cesc/cesc.hpp>

#include <string>
#include <vector>

namespace cesc {

// A variable named in the call: copied from the .ces text at `origin`, or written by cesc.
struct CallName {
  std::string text;
  std::size_t origin = 0;
  bool copied = false;
};

struct ProblockCall {
  std::vector<Piece> pieces;            // every piece cesc writes is anchored at `anchor`
  std::vector<std::size_t> inputNames;  // piece indices inside ::ces::inputs(...)
  std::vector<std::size_t> outputNames; // piece indices inside ::ces::outputs(...)
  std::size_t lambda = 0;               // piece index of the lambda's "[&]("
};

// The call up to and including the space before the body's '{'.
ProblockCall problockCall(const std::string& keyword, const std::vector<CallName>& inputs,
                          const std::vector<CallName>& outputs, std::size_t anchor);

// The pieces' text, joined.
std::string joinedText(const std::vector<Piece>& pieces);

} // namespace cesc
