// The lexer pass: Clang's Lexer in raw mode over the .ces text.
//
// Raw mode gives comments, string literals (also raw strings) and character literals as single
// tokens (comments are skipped), so a `problock` inside any of them is never seen. Preprocessor
// lines (with their continuations) are skipped as a whole: a macro whose replacement text
// contains `problock` is not rewritten (docs/compiler.md: the keyword must be written literally).
//
// Over ~400 lines by a few: one pass over the token stream whose states share the lexer.
#include <cesc/cesc.hpp>

#include "problock_call.hpp"

#include <clang/Basic/IdentifierTable.h>
#include <clang/Basic/LangOptions.h>
#include <clang/Basic/SourceLocation.h>
#include <clang/Lex/Lexer.h>

#include <string>
#include <vector>

namespace cesc {
namespace {

struct Tok {
  clang::tok::TokenKind kind;
  std::size_t offset;
  std::size_t length;
  std::string_view text; // the spelling
  bool is(clang::tok::TokenKind k) const { return kind == k; }
  bool isIdent() const { return kind == clang::tok::raw_identifier; }
  bool isIdent(std::string_view s) const { return isIdent() && text == s; }
  std::size_t end() const { return offset + length; }
};

// `text` in single quotes, for diagnostics. Built by appending to a reserved string: the
// equivalent "'" + std::string(text) inserts at the front, which GCC 12 at -O3 misreads as an
// overlapping memcpy (a false -Wrestrict).
std::string quoted(std::string_view text) {
  std::string s;
  s.reserve(text.size() + 2);
  s += '\'';
  s.append(text);
  s += '\'';
  return s;
}

clang::LangOptions cxxLangOptions() {
  clang::LangOptions lo;
  lo.CPlusPlus = lo.CPlusPlus11 = lo.CPlusPlus14 = lo.CPlusPlus17 = lo.CPlusPlus20 = 1;
  lo.LineComment = 1;
  lo.Bool = 1;
  lo.Digraphs = 1;
  lo.CXXOperatorNames = 1;
  return lo;
}

// All tokens outside preprocessor lines.
std::vector<Tok> tokenize(std::string_view text, const clang::LangOptions& lo) {
  std::vector<Tok> toks;
  // The raw lexer needs a NUL after the buffer: copy once.
  std::string buf(text);
  const char* begin = buf.c_str();
  const clang::SourceLocation base = clang::SourceLocation::getFromRawEncoding(1);
  clang::Lexer lexer(base, lo, begin, begin, begin + buf.size());
  lexer.SetCommentRetentionState(false);
  clang::Token t;
  bool inDirective = false;
  for (;;) {
    lexer.LexFromRawLexer(t);
    if (t.is(clang::tok::eof)) break;
    if (t.isAtStartOfLine()) inDirective = false;
    if (t.is(clang::tok::hash) && t.isAtStartOfLine()) inDirective = true;
    if (t.is(clang::tok::hashhash) && t.isAtStartOfLine()) inDirective = true;
    if (inDirective) continue;
    std::size_t off = t.getLocation().getRawEncoding() - base.getRawEncoding();
    std::size_t len = t.getLength();
    // A token may start with line splices (a backslash at the end of a line, removed before
    // C++ is tokenized): its offset is its first character's after them, so that an edit of
    // the token (a brace, main's name) replaces the token's own text. A splice is what Clang's
    // lexer takes for one: the backslash, horizontal white space, then one line end ('\n' or
    // '\r' alone, or the pair "\r\n" or "\n\r").
    while (len >= 2 && text[off] == '\\') {
      const std::size_t end = off + len;
      std::size_t k = off + 1;
      while (k < end && (text[k] == ' ' || text[k] == '\t' || text[k] == '\f' || text[k] == '\v'))
        ++k;
      if (k >= end || (text[k] != '\n' && text[k] != '\r')) break;
      ++k;
      if (k < end && (text[k] == '\n' || text[k] == '\r') && text[k] != text[k - 1]) ++k;
      len -= k - off;
      off = k;
    }
    toks.push_back(Tok{t.getKind(), off, len, text.substr(off, len)});
  }
  return toks;
}

class Parser {
public:
  Parser(std::string_view text, LexResult& r)
      : text_(text), r_(r), lo_(cxxLangOptions()), toks_(tokenize(text, lo_)) {}

  void run() {
    enum class Brace { Other, ProblockBody, MainBody };
    struct Open {
      Brace kind;
      int block; // ProblockBody: the problock's index
    };
    std::vector<Open> stack;
    std::vector<std::size_t> pendingBlockBrace; // token index of a problock's '{' -> block
    std::vector<int> pendingBlock;
    std::size_t mainBrace = npos;
    bool mainClosed = false;
    for (std::size_t i = 0; i < toks_.size(); ++i) {
      const Tok& t = toks_[i];
      if (t.is(clang::tok::l_brace)) {
        Open o{Brace::Other, -1};
        if (!pendingBlockBrace.empty() && pendingBlockBrace.back() == i) {
          o = Open{Brace::ProblockBody, pendingBlock.back()};
          pendingBlockBrace.pop_back();
          pendingBlock.pop_back();
          // `int main() problock (..) {`: not a body of main (Clang reports it); nothing to add
          if (i == mainBrace) r_.main.hasBody = false;
        } else if (i == mainBrace) {
          o = Open{Brace::MainBody, -1};
        }
        stack.push_back(o);
        continue;
      }
      if (t.is(clang::tok::r_brace)) {
        if (stack.empty()) continue; // unbalanced: Clang reports it
        Open o = stack.back();
        stack.pop_back();
        if (o.kind == Brace::ProblockBody)
          r_.problocks[static_cast<std::size_t>(o.block)].closeBrace = t.offset;
        if (o.kind == Brace::MainBody) {
          r_.main.closeBrace = t.offset;
          r_.main.lastTokenEnd = toks_[i - 1].end();
          mainClosed = true;
        }
        continue;
      }
      if ((t.isIdent("problock") || t.isIdent("probloop")) && next(i).is(clang::tok::l_paren) &&
          startsStatement(i)) {
        int parent = -1;
        for (auto it = stack.rbegin(); it != stack.rend(); ++it)
          if (it->kind == Brace::ProblockBody) {
            parent = it->block;
            break;
          }
        std::size_t brace = 0;
        ProblockInfo info;
        if (parseHeader(i, info, brace)) {
          info.parent = parent;
          r_.problocks.push_back(info);
          pendingBlockBrace.push_back(brace);
          pendingBlock.push_back(static_cast<int>(r_.problocks.size() - 1));
          i = brace - 1; // the '{' is handled by the next iteration
        }
        continue;
      }
      if (t.isIdent("main") && stack.empty() && !r_.main.found && next(i).is(clang::tok::l_paren) &&
          !afterMemberOrScope(i))
        parseMain(i, mainBrace);
    }
    // An unclosed main would get its `return 0;` and the generated main in the wrong place, and
    // Clang's errors would then point at cesc's text: report it here, at main's '{'.
    if (r_.main.hasBody && !mainClosed)
      error(toks_[mainBrace].offset, "the body of main is never closed: expected '}'");
    for (const Open& o : stack)
      if (o.kind == Brace::ProblockBody) {
        const ProblockInfo& b = r_.problocks[static_cast<std::size_t>(o.block)];
        error(b.keywordOffset, "the body of this " + b.keyword + " is never closed: expected '}'");
      }
  }

private:
  const Tok& next(std::size_t i) const {
    static const Tok eof{clang::tok::eof, 0, 0, {}};
    return i + 1 < toks_.size() ? toks_[i + 1] : eof;
  }
  bool afterMemberOrScope(std::size_t i) const {
    if (i == 0) return false;
    const Tok& p = toks_[i - 1];
    return p.is(clang::tok::period) || p.is(clang::tok::arrow) || p.is(clang::tok::coloncolon) ||
           p.is(clang::tok::tilde);
  }
  // A problock is a statement: at the start of the file or after ; { } ) : else do.
  // Anything else (t.problock(...), int problock(int), ces::problock(...)) is a plain name.
  bool startsStatement(std::size_t i) const {
    if (i == 0) return true;
    const Tok& p = toks_[i - 1];
    return p.is(clang::tok::semi) || p.is(clang::tok::l_brace) || p.is(clang::tok::r_brace) ||
           p.is(clang::tok::r_paren) || p.is(clang::tok::colon) || p.isIdent("else") ||
           p.isIdent("do");
  }
  std::size_t offsetOf(std::size_t i) const {
    return i < toks_.size() ? toks_[i].offset : text_.size();
  }
  void error(std::size_t off, std::string msg) {
    r_.messages.push_back(LocatedMessage{off, Severity::Error, std::move(msg)});
  }
  std::string describe(std::size_t i) const {
    if (i >= toks_.size()) return "the end of the file";
    return quoted(toks_[i].text);
  }
  bool isKeyword(std::string_view name) const {
    // One table of the C++20 keywords, built once and only read (find() adds nothing).
    static const clang::IdentifierTable keywords(cxxLangOptions());
    const auto it = keywords.find(llvm::StringRef(name.data(), name.size()));
    return it != keywords.end() && it->getValue()->isKeyword(lo_);
  }

  // problock ( [name {, name}] ; name {, name} ) {
  bool parseHeader(std::size_t kw, ProblockInfo& info, std::size_t& brace) {
    info.keyword = std::string(toks_[kw].text);
    info.keywordOffset = toks_[kw].offset;
    const std::string what = "the " + info.keyword + " header";
    std::size_t j = kw + 2;
    auto name = [&](std::vector<HeaderName>& list, const char* role) -> bool {
      if (j >= toks_.size()) {
        error(offsetOf(j), "expected a variable name in " + what + ", found the end of the file");
        return false;
      }
      const Tok& t = toks_[j];
      if (!t.isIdent()) {
        error(t.offset, "expected a variable name in " + what + ", found " + describe(j));
        return false;
      }
      if (isKeyword(t.text)) {
        error(t.offset, quoted(t.text) + " is not a variable name; " + what +
                            " lists variables: (inputs; outputs)");
        return false;
      }
      for (const HeaderName& h : list)
        if (h.name == t.text) {
          error(t.offset,
                quoted(t.text) + " is listed twice among the " + info.keyword + "'s " + role);
          return false;
        }
      list.push_back(HeaderName{std::string(t.text), t.offset});
      ++j;
      return true;
    };
    auto notAName = [&](std::size_t at) {
      // x.y, x[i], f(x), x->y: only plain variable names may be listed
      error(toks_[at].offset, "expected ',' or ';' after '" + std::string(toks_[at - 1].text) +
                                  "' in " + what + "; only variable names can be listed");
    };
    // Names separated by commas up to `end` (consumed); the other list's end there is `misplaced`.
    auto nameList = [&](std::vector<HeaderName>& list, const char* role, clang::tok::TokenKind end,
                        clang::tok::TokenKind other, const std::string& misplaced) {
      for (;;) {
        if (!name(list, role)) return false;
        if (j >= toks_.size()) {
          error(offsetOf(j), "unexpected end of file in " + what);
          return false;
        }
        if (toks_[j].is(clang::tok::comma)) {
          ++j;
          continue;
        }
        if (toks_[j].is(end)) {
          ++j;
          return true;
        }
        if (toks_[j].is(other)) {
          error(toks_[j].offset, misplaced);
          return false;
        }
        notAName(j);
        return false;
      }
    };
    const std::string form = info.keyword + " (inputs; outputs)";
    // inputs (none: the header starts with ';')
    if (j < toks_.size() && toks_[j].is(clang::tok::semi))
      ++j;
    else if (!nameList(info.inputs, "inputs", clang::tok::semi, clang::tok::r_paren,
                       what + " needs ';' between its inputs and its outputs: " + form))
      return false;
    // outputs
    if (j < toks_.size() && toks_[j].is(clang::tok::r_paren)) {
      error(toks_[j].offset, "a " + info.keyword + " needs at least one output variable after ';'");
      return false;
    }
    if (!nameList(info.outputs, "outputs", clang::tok::r_paren, clang::tok::semi,
                  what + " has more than one ';': " + form))
      return false;
    if (j >= toks_.size() || !toks_[j].is(clang::tok::l_brace)) {
      error(offsetOf(j), "expected '{' after " + what + ", found " + describe(j));
      return false;
    }
    info.openBrace = toks_[j].offset;
    brace = j;
    return true;
  }

  void parseMain(std::size_t i, std::size_t& mainBrace) {
    bool needsType = false;
    if (i == 0) {
      needsType = true;
    } else {
      const Tok& p = toks_[i - 1];
      if (p.is(clang::tok::semi) || p.is(clang::tok::r_brace))
        needsType = true;
      else if (!(p.isIdent("int") || p.isIdent("auto")))
        return; // not the program's main (e.g. a variable or a member named main)
    }
    // the parameter list
    std::size_t j = i + 1;
    int depth = 0;
    std::size_t close = npos;
    for (; j < toks_.size(); ++j) {
      if (toks_[j].is(clang::tok::l_paren)) ++depth;
      if (toks_[j].is(clang::tok::r_paren) && --depth == 0) {
        close = j;
        break;
      }
    }
    if (close == npos) return;
    const bool params = close > i + 2 && !(close == i + 3 && toks_[i + 2].isIdent("void"));
    // up to the body's '{' or a ';' (a declaration)
    std::size_t k = close + 1;
    for (; k < toks_.size(); ++k)
      if (toks_[k].is(clang::tok::l_brace) || toks_[k].is(clang::tok::semi)) break;
    if (k >= toks_.size()) return;
    r_.main.found = true;
    r_.main.nameOffset = toks_[i].offset;
    r_.main.needsReturnType = needsType;
    r_.main.hasParameters = params;
    if (toks_[k].is(clang::tok::l_brace)) {
      r_.main.hasBody = true;
      mainBrace = k;
    }
  }

  std::string_view text_;
  LexResult& r_;
  clang::LangOptions lo_;
  std::vector<Tok> toks_;
};

} // namespace

LexResult lexPass(std::string_view text) {
  LexResult r;
  Parser p(text, r);
  p.run();
  return r;
}

LexEdits makeLexEdits(const SourceText& src, const LexResult& lex, const std::string& userMain) {
  LexEdits le;
  // A body's braces may be the digraphs <% and %>: the edits then cover the whole token and
  // write the brace as cesc's text.
  auto isDigraph = [&](std::size_t at) {
    return src.text().compare(at, 2, "<%") == 0 || src.text().compare(at, 2, "%>") == 0;
  };
  auto synth = [](std::string s, std::size_t anchor) { return Piece{std::move(s), false, anchor}; };
  auto copy = [](const std::string& s, std::size_t at) { return Piece{s, true, at}; };
  for (const ProblockInfo& b : lex.problocks) {
    auto isOutput = [&](const std::string& n) {
      for (const HeaderName& o : b.outputs)
        if (o.name == n) return true;
      return false;
    };
    // A name listed as both input and output is an output only.
    std::vector<CallName> ins, outs;
    for (const HeaderName& h : b.inputs)
      if (!isOutput(h.name)) ins.push_back(CallName{h.name, h.offset, true});
    for (const HeaderName& o : b.outputs) outs.push_back(CallName{o.name, o.offset, true});
    ProblockCall call = problockCall(b.keyword, ins, outs, b.keywordOffset);
    Edit e;
    e.begin = b.keywordOffset;
    e.end = b.openBrace + (isDigraph(b.openBrace) ? 2 : 1);
    e.pieces = std::move(call.pieces);
    LexEdits::HeaderPieces hp;
    hp.inputNames = std::move(call.inputNames);
    hp.outputNames = std::move(call.outputNames);
    for (const CallName& n : ins) hp.inputNameText.push_back(n.text);
    for (const CallName& n : outs) hp.outputNameText.push_back(n.text);
    hp.lambda = call.lambda;
    hp.brace = e.pieces.size();
    e.pieces.push_back(isDigraph(b.openBrace) ? synth("{", b.openBrace) : copy("{", b.openBrace));
    le.headerEdit.push_back(le.edits.size());
    le.edits.push_back(std::move(e));
    le.pieces.push_back(std::move(hp));

    Edit end;
    end.begin = b.closeBrace;
    end.end = b.closeBrace + (isDigraph(b.closeBrace) ? 2 : 1);
    end.pieces.push_back(isDigraph(b.closeBrace) ? synth("}", b.closeBrace)
                                                 : copy("}", b.closeBrace));
    end.pieces.push_back(synth(");", b.closeBrace));
    le.endEdit.push_back(le.edits.size());
    le.edits.push_back(std::move(end));
  }
  if (lex.main.found) {
    Edit e;
    e.begin = lex.main.nameOffset;
    e.end = lex.main.nameOffset + 4;
    e.pieces.push_back(
        synth(std::string(lex.main.needsReturnType ? "int " : "") + userMain, lex.main.nameOffset));
    le.edits.push_back(std::move(e));
    if (lex.main.hasBody) {
      // Flowing off the end of main returns 0; of any other function it does not.
      Edit r;
      r.begin = r.end = lex.main.lastTokenEnd;
      r.order = EditOrder::MainReturn;
      r.pieces.push_back(synth(" return 0;", lex.main.closeBrace));
      le.edits.push_back(std::move(r));
    }
  }
  return le;
}

} // namespace cesc
