// Diagnostics of the semantic pass (diagnostics.hpp).
//
// The merge drops what cesc reports better itself: the "to 'bool'" error of a prob<> condition,
// errors in a problock header cesc has already reported, the "member reference base type" error
// of `x.train(t)` on a double, and errors inside a statement that is lifted (they are checked
// again on the lifted text). A prob<> where C++ wants a truth value gets cesc's advice instead of
// Clang's message and notes. Notes follow the diagnostic they belong to; groups are sorted by
// .ces offset, cesc's own diagnostics among them.
#include "diagnostics.hpp"

#include <algorithm>

namespace cesc::sema {

using namespace clang;

void Collector::HandleDiagnostic(DiagnosticsEngine::Level level, const clang::Diagnostic& info) {
  DiagnosticConsumer::HandleDiagnostic(level, info);
  RawDiag d;
  switch (level) {
  case DiagnosticsEngine::Ignored:
    return;
  case DiagnosticsEngine::Note:
    d.severity = Severity::Note;
    break;
  case DiagnosticsEngine::Remark:
  case DiagnosticsEngine::Warning:
    d.severity = Severity::Warning;
    break;
  case DiagnosticsEngine::Error:
    d.severity = Severity::Error;
    break;
  case DiagnosticsEngine::Fatal:
    d.severity = Severity::Fatal;
    break;
  }
  d.id = info.getID();
  llvm::SmallString<256> msg;
  info.FormatDiagnostic(msg);
  d.message = std::string(msg.str());
  if (level == DiagnosticsEngine::Warning) {
    llvm::StringRef flag = DiagnosticIDs::getWarningOptionForDiag(d.id);
    if (!flag.empty()) d.message += " [-W" + flag.str() + "]";
  }
  if (info.hasSourceManager() && info.getLocation().isValid()) {
    SourceManager& sm = info.getSourceManager();
    SourceLocation loc = sm.getFileLoc(info.getLocation());
    if (sm.getFileID(loc) == sm.getMainFileID()) {
      d.inMain = true;
      d.gen = sm.getFileOffset(loc);
    } else {
      PresumedLoc p = sm.getPresumedLoc(loc);
      if (p.isValid()) {
        d.file = p.getFilename();
        d.line = p.getLine();
        d.column = p.getColumn();
        bool invalid = false;
        const char* data = sm.getCharacterData(loc, &invalid);
        if (!invalid && data) {
          const unsigned col = sm.getSpellingColumnNumber(loc);
          const char* b = data - (col - 1);
          const char* e = data;
          while (*e && *e != '\n' && *e != '\r') ++e;
          d.sourceLine.assign(b, e);
        }
      }
    }
  }
  diags.push_back(std::move(d));
}

namespace {

bool isProbToBool(const std::string& m) {
  return m.rfind("no viable conversion from ", 0) == 0 && m.find("prob<") != std::string::npos &&
         m.size() >= 9 && m.compare(m.size() - 9, 9, "to 'bool'") == 0;
}
std::string probTypeIn(const std::string& m) {
  std::size_t a = m.find("(aka '");
  if (a != std::string::npos) {
    a += 6;
    const std::size_t e = m.find('\'', a);
    std::string t = m.substr(a, e - a);
    return t.rfind("ces::", 0) == 0 ? t : "ces::" + t;
  }
  a = m.find('\'');
  const std::size_t e = m.find('\'', a + 1);
  return m.substr(a + 1, e - a - 1);
}
bool afterWhileParen(const std::string& t, std::size_t g) {
  if (g == npos || g > t.size()) return false;
  std::size_t i = g;
  auto skip = [&] {
    while (i > 0 && (t[i - 1] == ' ' || t[i - 1] == '\t' || t[i - 1] == '\n' || t[i - 1] == '\r'))
      --i;
  };
  skip();
  if (i == 0 || t[i - 1] != '(') return false;
  --i;
  skip();
  return i >= 5 && t.compare(i - 5, 5, "while") == 0;
}

bool contains(const GenRanges& rs, std::size_t g) {
  for (const auto& [b, e] : rs)
    if (g >= b && g <= e) return true;
  return false;
}

} // namespace

void mergeDiagnostics(const std::vector<RawDiag>& raw, State& state, bool ran, SemaOutput& out) {
  const SemaInput& in = *state.in;
  const SourceText& src = *in.source;
  const Emitted& gen = *in.generated;
  struct Group {
    std::size_t key;
    std::vector<Diagnostic> ds;
  };
  std::vector<Group> groups;
  std::size_t lastKey = 0;
  bool dropping = false;
  auto inBadHeader = [&](std::size_t origin) {
    for (int b : state.badBlocks) {
      const BlockSite& s = in.blocks[static_cast<std::size_t>(b)];
      if (origin >= s.keywordOrigin && origin <= s.braceOrigin) return true;
    }
    return false;
  };
  auto inBody = [&](std::size_t origin) {
    for (const BlockSite& s : in.blocks)
      if (origin > s.braceOrigin && origin < s.closeOrigin) return true;
    return false;
  };
  for (const RawDiag& r : raw) {
    if (r.severity == Severity::Note) {
      if (dropping || groups.empty()) continue;
    } else {
      dropping = false;
    }
    Diagnostic d;
    std::size_t origin = npos;
    if (r.inMain) {
      origin = gen.toOrigin(r.gen);
      // Text cesc inserted has no origin of its own: such a diagnostic (an unclosed
      // `#include <...` reaching the end of the file, say) is reported at the nearest .ces
      // position before it, so every error keeps a file:line:col.
      for (std::size_t g = r.gen; origin == npos && g > 0 && g <= gen.text.size();)
        origin = gen.toOrigin(--g);
      if (r.severity != Severity::Note) {
        const bool boolConversion = r.message.find("to 'bool'") != std::string::npos;
        if ((boolConversion && contains(state.conditionRanges, r.gen)) ||
            (origin != npos && inBadHeader(origin))) {
          dropping = true;
          continue;
        }
        if (r.message.rfind("member reference base type", 0) == 0 &&
            contains(state.trainRanges, r.gen)) {
          dropping = true; // `x.train(t)` on a double: x becomes a ces::tracked_double
          continue;
        }
        if (contains(state.liftRanges, r.gen)) {
          // Code inside an `if` that is lifted may be valid only once its prob<> variables
          // are plain values: checked again on the lifted text.
          dropping = true;
          if (r.severity >= Severity::Error) out.recheck = true;
          continue;
        }
      }
      std::string msg = r.message;
      if (r.severity != Severity::Note && isProbToBool(r.message)) {
        // A prob<> where C++ wants a truth value (an initialiser, an argument, a do-while's
        // condition, which Clang drops from the AST): the same advice, without the notes.
        msg = "a value of type '" + probTypeIn(r.message) + "' has no truth value";
        if (afterWhileParen(gen.text, r.gen))
          msg = "the condition of this 'do-while' loop has type '" + probTypeIn(r.message) +
                "', which has no truth value: a loop cannot run once per draw";
        msg += std::string("; ") + kAdvice;
        d = makeDiagnostic(src, origin, r.severity, msg);
        dropping = true;
        if (origin != npos) lastKey = origin;
        groups.push_back(Group{lastKey, {std::move(d)}});
        continue;
      }
      if (origin != npos && inBody(origin)) {
        if (r.id == diag::err_break_not_in_loop_or_switch)
          msg = "'break' cannot leave a problock: its body runs once per joint draw of the inputs";
        else if (r.id == diag::err_continue_not_in_loop)
          msg = "'continue' cannot leave a problock: its body runs once per joint draw of the "
                "inputs";
        else if (r.id == diag::err_undeclared_label_use)
          msg = "'goto' cannot leave a problock (" + r.message + ")";
      }
      if (origin == npos && r.message.find("ces/ces.hpp") != std::string::npos)
        msg += " (included by cesc's prelude; give the runtime's include directory with "
               "--runtime-include or CESC_RUNTIME_INCLUDE)";
      d = makeDiagnostic(src, origin, r.severity, msg);
    } else {
      d.severity = r.severity;
      d.message = r.message;
      d.file = r.file;
      d.line = r.line;
      d.column = r.column;
      d.sourceLine = r.sourceLine;
    }
    if (r.severity == Severity::Note) {
      groups.back().ds.push_back(std::move(d));
      continue;
    }
    if (origin != npos) lastKey = origin;
    groups.push_back(Group{lastKey, {std::move(d)}});
  }
  const bool fatal = std::any_of(raw.begin(), raw.end(),
                                 [](const RawDiag& r) { return r.severity == Severity::Fatal; });
  if (fatal) state.mine.clear(); // the AST is incomplete after a fatal error
  for (const State::Mine& m : state.mine)
    groups.push_back(Group{m.origin == npos ? 0 : m.origin,
                           {makeDiagnostic(src, m.origin, m.severity, m.message)}});
  std::stable_sort(groups.begin(), groups.end(),
                   [](const Group& a, const Group& b) { return a.key < b.key; });
  for (Group& g : groups)
    for (Diagnostic& d : g.ds) out.diagnostics.push_back(std::move(d));
  if (!ran && raw.empty())
    out.diagnostics.push_back(
        Diagnostic{Severity::Error, "the C++ front end failed", src.name(), 0, 0, {}});
}

} // namespace cesc::sema
