// The emitter: the .ces text with edits applied, plus the map back to the .ces text.
//
// Lines are kept in step with the .ces file: after an edit the next copied text is moved to its
// original line (by newlines, or by a #line directive when the output is ahead) and, where the
// output line is still short of it, to its original column (by spaces). So the #line directives
// make compile errors and debuggers point at the right .ces line; columns are exact everywhere
// except after text cesc inserted on the same line.
#include <cesc/cesc.hpp>

#include <algorithm>
#include <numeric>

namespace cesc {
namespace {

std::string quoted(const std::string& s) {
  std::string q = "\"";
  for (char c : s) {
    if (c == '\\' || c == '"') q += '\\';
    q += c;
  }
  return q + '"';
}

class Writer {
public:
  Writer(const SourceText& src, const EmitOptions& opt, Emitted& out)
      : src_(src), opt_(opt), out_(out) {}

  void raw(const std::string& s) { // prelude/epilogue: not mapped
    out_.text += s;
    advance(s);
  }
  void setLine(unsigned l) {
    line_ = l;
    col_ = 1;
  }
  void lineDirective(unsigned l) {
    out_.text += "#line " + std::to_string(l) + " " + quoted(opt_.lineFileName) + "\n";
    setLine(l);
  }
  std::size_t piece(const Piece& p) {
    const std::size_t at = out_.text.size();
    if (!p.text.empty()) {
      out_.segments.push_back(Segment{at, p.text.size(), p.origin, p.copied});
      out_.text += p.text;
      advance(p.text);
    }
    return at;
  }
  void copy(std::size_t b, std::size_t e, bool resync) {
    if (b >= e) return;
    if (resync) this->resync(b);
    piece(Piece{src_.text().substr(b, e - b), true, b});
  }

private:
  void advance(const std::string& s) {
    for (char c : s) {
      if (c == '\n') {
        ++line_;
        col_ = 1;
      } else {
        ++col_;
      }
    }
  }
  bool restOfLineBlank(std::size_t at) const {
    const std::string& t = src_.text();
    std::size_t i = at;
    while (i < t.size() && (t[i] == ' ' || t[i] == '\t' || t[i] == '\r')) ++i;
    return i >= t.size() || t[i] == '\n' || t.compare(i, 2, "//") == 0;
  }
  void pad(std::size_t at, unsigned col) {
    if (col_ < col && !restOfLineBlank(at)) piece(Piece{std::string(col - col_, ' '), false, at});
  }
  void resync(std::size_t at) {
    const unsigned line = src_.line(at);
    const unsigned col = src_.column(at);
    if (line_ < line) {
      piece(Piece{std::string(line - line_, '\n'), false, at});
      pad(at, col);
    } else if (line_ == line) {
      pad(at, col);
    } else if (opt_.lineDirectives) {
      piece(Piece{"\n", false, at});
      lineDirective(line);
      pad(at, col);
    }
  }

  const SourceText& src_;
  const EmitOptions& opt_;
  Emitted& out_;
  unsigned line_ = 1;
  unsigned col_ = 1;
};

} // namespace

Emitted emit(const SourceText& src, const std::vector<Edit>& edits, const EmitOptions& opt) {
  Emitted out;
  Writer w(src, opt, out);
  w.raw(opt.prelude);
  if (opt.lineDirectives)
    w.lineDirective(1);
  else
    w.setLine(1);
  std::vector<std::size_t> order(edits.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const Edit& x = edits[a];
    const Edit& y = edits[b];
    if (x.begin != y.begin) return x.begin < y.begin;
    // at one offset: insertions (in `order`) before a replacement that starts there
    const bool xi = x.begin == x.end, yi = y.begin == y.end;
    if (xi != yi) return xi;
    return x.order < y.order;
  });
  out.pieceOffsets.resize(edits.size());
  std::size_t cur = 0;
  bool dirty = false;
  for (std::size_t idx : order) {
    const Edit& e = edits[idx];
    if (e.begin < cur) continue; // overlapping edit: callers never produce one
    if (e.begin > cur) {
      w.copy(cur, e.begin, dirty);
      dirty = false;
    }
    for (const Piece& p : e.pieces) out.pieceOffsets[idx].push_back(w.piece(p));
    cur = e.end;
    dirty = true;
  }
  w.copy(cur, src.text().size(), dirty);
  w.raw(opt.epilogue);
  return out;
}

std::size_t Emitted::toOrigin(std::size_t gen) const {
  auto it = std::upper_bound(segments.begin(), segments.end(), gen,
                             [](std::size_t g, const Segment& s) { return g < s.gen; });
  if (it == segments.begin()) return npos;
  --it;
  if (gen >= it->gen + it->length) {
    // between segments (a #line directive) or after the last one: the next segment's origin
    auto nx = it + 1;
    if (nx != segments.end()) return nx->origin;
    return npos;
  }
  return it->copied ? it->origin + (gen - it->gen) : it->origin;
}

bool Emitted::isCopied(std::size_t gen) const {
  auto it = std::upper_bound(segments.begin(), segments.end(), gen,
                             [](std::size_t g, const Segment& s) { return g < s.gen; });
  if (it == segments.begin()) return false;
  --it;
  return gen < it->gen + it->length && it->copied;
}

} // namespace cesc
