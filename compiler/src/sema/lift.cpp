// Lifting of the semantic pass: an `if` (with its else-if chain) outside a problock whose
// condition is a ces::prob<...> becomes a Lift, a problock around the statement as written whose
// inputs are the prob<> variables it reads and whose outputs those it assigns (the Scan of
// effects.cpp finds them). The statement must come from the .ces text (not a macro), change no
// plain state and call nothing with effects, and assign at least one prob<> variable. Inside a
// problock body, or as a loop's condition, such a condition is an error. Its range ends at the
// statement's last token, or at the ';' of an expression statement.
#include "analyzer.hpp"
#include "ces_types.hpp"
#include "effects.hpp"

#include <algorithm>
#include <set>

namespace cesc::sema {

using namespace clang;

const char* const kAdvice =
    "decide on a plain value instead, e.g. 'if (P(cond) > 0.5)' or a conversion such as "
    "'double(x) > 0.5'";

namespace {

// Whether the statement ends with a ';' of its own (an expression statement, a jump, a
// do-while), after following else branches, loop bodies and labels to its last statement.
bool needsSemicolon(const Stmt* s) {
  for (;;) {
    if (const auto* i = dyn_cast<IfStmt>(s)) {
      s = i->getElse() ? i->getElse() : i->getThen();
      continue;
    }
    if (const auto* w = dyn_cast<WhileStmt>(s)) {
      s = w->getBody();
      continue;
    }
    if (const auto* f = dyn_cast<ForStmt>(s)) {
      s = f->getBody();
      continue;
    }
    if (const auto* f = dyn_cast<CXXForRangeStmt>(s)) {
      s = f->getBody();
      continue;
    }
    if (const auto* l = dyn_cast<LabelStmt>(s)) {
      s = l->getSubStmt();
      continue;
    }
    if (const auto* sw = dyn_cast<SwitchStmt>(s)) {
      s = sw->getBody();
      continue;
    }
    break;
  }
  return isa<Expr>(s) || isa<ReturnStmt>(s) || isa<BreakStmt>(s) || isa<ContinueStmt>(s) ||
         isa<GotoStmt>(s) || isa<DoStmt>(s);
}

} // namespace

bool Analyzer::TraverseIfStmt(IfStmt* s) {
  if (!s->isConstexpr())
    if (const Expr* pe = probCondition(s->getCond())) {
      condition(s->getCond());
      if (lifting_ == 0) {
        if (!blocks_.empty())
          insideBlock(s->getCond(), pe, "if");
        else
          lift(s);
      }
      ++lifting_;
      bool r = Base::TraverseIfStmt(s);
      --lifting_;
      return r;
    }
  return Base::TraverseIfStmt(s);
}

bool Analyzer::TraverseWhileStmt(WhileStmt* s) {
  loopCondition(s->getCond(), "while");
  return Base::TraverseWhileStmt(s);
}

bool Analyzer::TraverseDoStmt(DoStmt* s) {
  loopCondition(s->getCond(), "do-while");
  return Base::TraverseDoStmt(s);
}

bool Analyzer::TraverseForStmt(ForStmt* s) {
  loopCondition(s->getCond(), "for");
  return Base::TraverseForStmt(s);
}

void Analyzer::condition(const Expr* cond) {
  const std::size_t b = gen(cond->getBeginLoc()), e = gen(cond->getEndLoc());
  if (b != npos && e != npos) s_.conditionRanges.emplace_back(b, e);
}

void Analyzer::insideBlock(const Expr* cond, const Expr* pe, const char* kw) {
  report(cond->getBeginLoc(), Severity::Error,
         std::string("the condition of this '") + kw + "' has type '" +
             typeName(pe->getType(), ctx_) +
             "' inside a problock body; list its prob<> variables in the problock's header "
             "so that they are plain values here, or " +
             kAdvice);
}

void Analyzer::loopCondition(Expr* cond, const char* kw) {
  const Expr* pe = cond ? probCondition(cond) : nullptr;
  if (!pe) return;
  condition(cond);
  if (lifting_ > 0) return; // plain once the enclosing if is lifted
  if (!blocks_.empty()) {
    insideBlock(cond, pe, kw);
    return;
  }
  report(cond->getBeginLoc(), Severity::Error,
         std::string("the condition of this '") + kw + "' loop has type '" +
             typeName(pe->getType(), ctx_) +
             "', which has no truth value: a loop cannot run once per draw; " + kAdvice);
}

void Analyzer::lift(IfStmt* s) {
  const Emitted& g = *s_.in->generated;
  const std::size_t gb = gen(s->getBeginLoc());
  if (gb == npos || !g.isCopied(gb) || s->getBeginLoc().isMacroID()) {
    report(s->getBeginLoc(), Severity::Error,
           std::string("this 'if' has a probabilistic condition but comes from a macro, so cesc "
                       "cannot run it per draw; ") +
               kAdvice);
    return;
  }
  SourceLocation endTok = sm_.getFileLoc(s->getEndLoc());
  SourceLocation after = Lexer::getLocForEndOfToken(endTok, 0, sm_, ctx_.getLangOpts());
  std::size_t ge = gen(after);
  if (needsSemicolon(s)) {
    if (auto t = Lexer::findNextToken(endTok, sm_, ctx_.getLangOpts()); t && t->is(tok::semi))
      ge = gen(t->getEndLoc());
  }
  if (ge == npos || ge == 0 || !g.isCopied(ge - 1)) {
    report(s->getBeginLoc(), Severity::Error,
           std::string("cesc cannot find the end of this 'if' with a probabilistic condition; ") +
               kAdvice);
    return;
  }
  Scan scan(*this, s, false);
  scan.TraverseStmt(s);
  const std::string cond = "this 'if' has a probabilistic condition, so cesc runs it once per draw";
  if (!scan.problems.empty()) {
    std::set<std::size_t> seen;
    for (const Scan::Problem& p : scan.problems) {
      if (!seen.insert(p.gen).second) continue;
      reportOrigin(p.gen == npos ? g.toOrigin(gb) : g.toOrigin(p.gen), Severity::Error,
                   cond + ", but it " + p.what + "; " + kAdvice);
    }
    return;
  }
  if (scan.writes.empty()) {
    report(s->getBeginLoc(), Severity::Error,
           cond + ", but it assigns no prob<> variable, so that changes nothing; " + kAdvice);
    return;
  }
  Lift l;
  l.begin = g.toOrigin(gb);
  l.end = g.toOrigin(ge - 1) + 1;
  for (const ValueDecl* d : scan.reads)
    if (std::find(scan.writes.begin(), scan.writes.end(), d) == scan.writes.end())
      l.inputs.push_back(d->getNameAsString());
  for (const ValueDecl* d : scan.writes) l.outputs.push_back(d->getNameAsString());
  s_.lifts.push_back(std::move(l));
  s_.liftRanges.emplace_back(gb, ge);
}

} // namespace cesc::sema
