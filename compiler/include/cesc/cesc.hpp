// cesc — the CES -> C++20 compiler, as a library.
//
// Pipeline (docs/compiler.md):
//   1. lexPass():   a raw clang::Lexer pass over the .ces text finds problock/probloop headers,
//                   their bodies and the user's main. Comments, strings, raw strings and
//                   preprocessor lines are single tokens or skipped, so they are never misread.
//   2. emit():      applies text edits to the original; everything not edited is copied byte for
//                   byte. It returns the generated C++ and a source map (generated offset ->
//                   .ces offset) and keeps line numbers in step (#line directives, padding).
//   3. analyze():   parses the generated C++ with Clang (libtooling, in memory), checks the
//                   problocks (header names, outputs, jumps, unlisted prob<> variables), finds
//                   `if`s with probabilistic conditions and turns each into a lift (a problock
//                   around the statement), and reports every other Clang diagnostic at its .ces
//                   location.
//   4. emit() again with the lifts added, if there are any.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace cesc {

inline constexpr std::size_t npos = static_cast<std::size_t>(-1);

// A source text with line lookup (1-based lines and columns; columns count bytes).
class SourceText {
public:
  SourceText() = default;
  SourceText(std::string name, std::string text);
  const std::string& name() const { return name_; }
  const std::string& text() const { return text_; }
  unsigned line(std::size_t offset) const;
  unsigned column(std::size_t offset) const;
  std::string_view lineText(unsigned line) const;
  std::size_t lineStart(unsigned line) const;
  unsigned lineCount() const { return static_cast<unsigned>(starts_.size()); }

private:
  std::string name_;
  std::string text_;
  std::vector<std::size_t> starts_;
};

// ---- diagnostics ----
enum class Severity { Note, Warning, Error, Fatal };

struct Diagnostic {
  Severity severity = Severity::Error;
  std::string message;
  std::string file;  // empty: no location
  unsigned line = 0; // 0: no line
  unsigned column = 0;
  std::string sourceLine; // the text of `line`, for the caret display
};

// Clang's format: `file:LINE:COL: error: message`, then the source line and a caret.
std::string formatDiagnostic(const Diagnostic& d);
Diagnostic makeDiagnostic(const SourceText& src, std::size_t offset, Severity s, std::string msg);
bool hasErrors(const std::vector<Diagnostic>& ds);

// ---- the lexer pass ----
struct HeaderName {
  std::string name;
  std::size_t offset = 0; // in the .ces text
};

struct ProblockInfo {
  std::string keyword; // "problock" or "probloop"
  std::size_t keywordOffset = 0;
  std::vector<HeaderName> inputs; // as written
  std::vector<HeaderName> outputs;
  std::size_t openBrace = 0;  // offset of the body's '{'
  std::size_t closeBrace = 0; // offset of the body's '}'
  int parent = -1;            // index of the enclosing problock, -1 at top level
};

struct MainInfo {
  bool found = false;
  std::size_t nameOffset = 0;   // offset of `main`
  bool needsReturnType = false; // the paper's `main(){`: cesc adds `int`
  bool hasParameters = false;   // int main(int argc, char** argv)
  bool hasBody = false;
  std::size_t closeBrace = 0;   // offset of the body's '}'
  std::size_t lastTokenEnd = 0; // end of the last token before that '}'
};

struct LocatedMessage {
  std::size_t offset = 0;
  Severity severity = Severity::Error;
  std::string message;
};

struct LexResult {
  std::vector<ProblockInfo> problocks; // in source order (outer before inner)
  MainInfo main;
  std::vector<LocatedMessage> messages;
  bool ok() const;
};

// Runs the raw-lexer pass. Needs no CompilerInstance.
LexResult lexPass(std::string_view text);

// ---- the emitter ----
struct Piece {
  std::string text;
  bool copied = false;    // text is the .ces text at `origin` (maps byte for byte)
  std::size_t origin = 0; // copied: where the text comes from; otherwise the anchor offset
};

// Where an insertion goes among the other insertions at the same .ces offset (increasing).
enum class EditOrder : int {
  Plain = 0,        // the lexer pass's headers, ends and main's name
  LiftEnd = 5,      // a lifted statement's " });": before the prefix of a lift starting there
  LiftBegin = 10,   // a lifted statement's problock prefix
  Insertion = 20,   // the semantic pass's insertions (fa names, train labels, retyping)
  MainReturn = 100, // main's " return 0;": after a lifted statement that ends there
};

// Replace [begin, end) of the .ces text by pieces (begin == end: an insertion). Edits must not
// overlap; insertions at one offset are applied in increasing `order`.
struct Edit {
  std::size_t begin = 0;
  std::size_t end = 0;
  std::vector<Piece> pieces;
  EditOrder order = EditOrder::Plain;
};

struct EmitOptions {
  bool lineDirectives = true;
  std::string lineFileName; // the name written into #line directives
  std::string prelude;      // text before the program (without the #line)
  std::string epilogue;     // text after it
};

struct Segment {
  std::size_t gen = 0;
  std::size_t length = 0;
  std::size_t origin = 0;
  bool copied = false;
};

struct Emitted {
  std::string text;
  std::vector<Segment> segments;                      // sorted by gen
  std::vector<std::vector<std::size_t>> pieceOffsets; // per edit (input order), per piece
  // The .ces offset a generated offset comes from (npos for the prelude/epilogue).
  std::size_t toOrigin(std::size_t gen) const;
  // Whether a generated offset lies in text copied from the .ces file.
  bool isCopied(std::size_t gen) const;
};

Emitted emit(const SourceText& src, const std::vector<Edit>& edits, const EmitOptions& opt);

// The name the user's main is given by default.
inline constexpr const char* kUserMain = "ces_user_main";

// The edits of the lexer pass: problock headers and ends, the renamed main. `headerEdit[i]` is
// the index in the result of problock i's header edit (its end edit follows it).
struct LexEdits {
  std::vector<Edit> edits;
  std::vector<std::size_t> headerEdit; // per problock
  // piece indices inside a header edit
  struct HeaderPieces {
    std::vector<std::size_t> inputNames;  // in ::ces::inputs(...), per emitted input
    std::vector<std::size_t> outputNames; // in ::ces::outputs(...)
    std::vector<std::string> inputNameText;
    std::vector<std::string> outputNameText;
    std::size_t lambda = 0; // the lambda's '['
    std::size_t brace = 0;  // the body's '{'
  };
  std::vector<HeaderPieces> pieces;
  std::vector<std::size_t> endEdit; // per problock: the edit of its '}'
};
// `userMain` is the name the program's main is given (kUserMain unless Options::entry says).
LexEdits makeLexEdits(const SourceText& src, const LexResult& lex,
                      const std::string& userMain = kUserMain);

// ---- translation ----
struct Options {
  bool lineDirectives = true;
  // Empty: main becomes kUserMain and a real main calling ces::run_program is emitted. A name:
  // main becomes that function and no main is emitted, so a host (a test, a benchmark, a robot
  // framework) links the program in and runs it itself. Must be an identifier other than main.
  std::string entry;
  bool semantic = true;               // false: lexer pass only (no lifting, no type checks)
  std::vector<std::string> extraArgs; // compiler arguments after `--`
  std::string runtimeInclude;         // empty: found automatically
  std::string resourceDir;            // empty: found automatically
  std::string executablePath;         // argv[0] resolved, for finding an installed tree
};

struct Result {
  bool ok = false;
  std::string output;
  std::vector<Diagnostic> diagnostics;
};

// `displayName` is the name used in diagnostics and #line directives (as given on the command
// line); `fullPath` is where the file is (includes are resolved relative to its directory).
Result translate(const std::string& displayName, const std::string& fullPath,
                 const std::string& source, const Options& opt);

// Where cesc looks for the runtime headers and Clang's resource directory.
std::string findRuntimeInclude(const Options& opt);
std::string findResourceDir(const Options& opt);

} // namespace cesc
