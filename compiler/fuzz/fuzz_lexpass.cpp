// libFuzzer target: cesc's lexer pass, then the emitter and the source map on what it found.
//
// Besides "no crash, no sanitizer report", it checks what the rest of cesc relies on: every
// offset the lexer pass reports lies in the text and points at what it names, and every piece of
// the emitted text that claims to be copied from the .ces file is that text.
//   build-fuzz/compiler/fuzz/cesc_fuzz_lexpass CORPUS_DIR   (docs/reliability.md)
#include <cesc/cesc.hpp>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

namespace {

[[noreturn]] void violated(const char* what, std::size_t at) {
  std::fprintf(stderr, "cesc_fuzz_lexpass: invariant violated: %s (offset %zu)\n", what, at);
  std::abort();
}
#define CHECK(cond, at)                                                                            \
  do {                                                                                             \
    if (!(cond)) violated(#cond, (at));                                                            \
  } while (0)

// A brace token: '{' or the digraph '<%'; '}' or '%>'.
bool isOpen(std::string_view t, std::size_t at) {
  return at < t.size() && (t[at] == '{' || t.substr(at, 2) == "<%");
}
bool isClose(std::string_view t, std::size_t at) {
  return at < t.size() && (t[at] == '}' || t.substr(at, 2) == "%>");
}

void checkLex(std::string_view t, const cesc::LexResult& r) {
  for (const cesc::LocatedMessage& m : r.messages) {
    CHECK(m.offset <= t.size(), m.offset);
    CHECK(!m.message.empty(), m.offset);
  }
  const bool ok = r.ok();
  for (std::size_t b = 0; b < r.problocks.size(); ++b) {
    const cesc::ProblockInfo& p = r.problocks[b];
    CHECK(p.keyword == "problock" || p.keyword == "probloop", p.keywordOffset);
    CHECK(t.substr(p.keywordOffset, p.keyword.size()) == p.keyword, p.keywordOffset);
    CHECK(isOpen(t, p.openBrace), p.openBrace);
    CHECK(p.keywordOffset < p.openBrace, p.openBrace);
    CHECK(!p.outputs.empty(), p.keywordOffset);
    CHECK(p.parent < static_cast<int>(b), p.keywordOffset);
    for (const auto* list : {&p.inputs, &p.outputs})
      for (const cesc::HeaderName& h : *list) {
        CHECK(h.offset > p.keywordOffset && h.offset < p.openBrace, h.offset);
        CHECK(t.substr(h.offset, h.name.size()) == h.name, h.offset);
      }
    if (ok) { // a body that is never closed is an error
      CHECK(p.closeBrace > p.openBrace && isClose(t, p.closeBrace), p.closeBrace);
      if (p.parent >= 0) {
        const cesc::ProblockInfo& q = r.problocks[static_cast<std::size_t>(p.parent)];
        CHECK(q.openBrace < p.keywordOffset && p.closeBrace < q.closeBrace, p.keywordOffset);
      }
    }
  }
  if (r.main.found) {
    CHECK(t.substr(r.main.nameOffset, 4) == "main", r.main.nameOffset);
    // a body of main that is never closed is an error (cesc would insert `return 0;` nowhere)
    if (r.main.hasBody && ok) {
      CHECK(r.main.closeBrace > r.main.nameOffset && isClose(t, r.main.closeBrace),
            r.main.closeBrace);
      CHECK(r.main.lastTokenEnd <= r.main.closeBrace, r.main.lastTokenEnd);
    }
  }
}

void checkEmitted(const cesc::SourceText& src, const cesc::Emitted& em, std::size_t preludeSize) {
  const std::string& t = src.text();
  std::size_t prevEnd = 0;
  for (const cesc::Segment& s : em.segments) {
    CHECK(s.gen >= prevEnd && s.gen + s.length <= em.text.size(), s.gen);
    prevEnd = s.gen + s.length;
    if (s.copied) {
      CHECK(s.origin + s.length <= t.size(), s.origin);
      CHECK(em.text.compare(s.gen, s.length, t, s.origin, s.length) == 0, s.gen);
    } else {
      CHECK(s.origin <= t.size(), s.origin);
    }
  }
  // The map answers for every generated offset with a .ces offset (or npos).
  const std::size_t step = em.text.size() / 512 + 1;
  for (std::size_t g = 0; g <= em.text.size(); g += step) {
    const std::size_t o = em.toOrigin(g);
    CHECK(o == cesc::npos || o <= t.size(), g);
    if (g < preludeSize) CHECK(o == cesc::npos || !em.isCopied(g), g);
  }
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const cesc::LexResult r = cesc::lexPass(text);
  checkLex(text, r);
  if (!r.ok()) return 0;
  const cesc::SourceText src("fuzz.ces", text);
  const cesc::LexEdits le = cesc::makeLexEdits(src, r);
  CHECK(le.headerEdit.size() == r.problocks.size() && le.endEdit.size() == r.problocks.size(), 0);
  for (const bool lines : {true, false}) {
    cesc::EmitOptions eo;
    eo.lineDirectives = lines;
    eo.lineFileName = "fuzz.ces";
    eo.prelude = "#include <ces/ces.hpp>\n";
    const cesc::Emitted em = cesc::emit(src, le.edits, eo);
    checkEmitted(src, em, eo.prelude.size());
    // translate() indexes the pieces of every header and end edit: none may have been dropped.
    for (std::size_t b = 0; b < r.problocks.size(); ++b) {
      CHECK(em.pieceOffsets[le.headerEdit[b]].size() == le.edits[le.headerEdit[b]].pieces.size(),
            r.problocks[b].keywordOffset);
      CHECK(em.pieceOffsets[le.endEdit[b]].size() == le.edits[le.endEdit[b]].pieces.size(),
            r.problocks[b].closeBrace);
    }
  }
  return 0;
}
