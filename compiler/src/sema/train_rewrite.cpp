// The .train() rewrite of the semantic pass (spec section 5).
//
// `x.train(t)` on a local double: Clang says "member reference base type 'double' is not a
// structure or union" and keeps a CallExpr whose callee is a RecoveryExpr around `x`. Such a
// variable gets the type ces::tracked_double; the prob<> conversions in its initialiser and in
// the expressions assigned to it become ces::expectation(). A plain-variable target is passed
// as the label, for tracked and prob<> train calls alike. The rewrite is a list of Insertions;
// the retyped program is parsed again (SemaOutput::recheck).
#include "analyzer.hpp"
#include "ces_types.hpp"

#include <cctype>

namespace cesc::sema {

using namespace clang;

namespace {

// The prob<> operand of a conversion prob<T> -> T, or null.
const Expr* probOperand(const Expr* e) {
  e = e->IgnoreImplicit();
  if (const auto* mc = dyn_cast<CXXMemberCallExpr>(e))
    if (isa_and_nonnull<CXXConversionDecl>(mc->getMethodDecl()) &&
        mc->getImplicitObjectArgument() && isProbType(mc->getImplicitObjectArgument()->getType()))
      return mc->getImplicitObjectArgument()->IgnoreImplicit();
  return nullptr;
}

} // namespace

bool Analyzer::VisitCallExpr(CallExpr* c) {
  if (auto* mc = dyn_cast<CXXMemberCallExpr>(c)) {
    const CXXMethodDecl* md = mc->getMethodDecl();
    if (md && md->getIdentifier() && md->getName() == "train" && mc->getImplicitObjectArgument() &&
        isProbType(mc->getImplicitObjectArgument()->getType()) && mc->getNumArgs() >= 1 &&
        (mc->getNumArgs() == 1 || isa<CXXDefaultArgExpr>(mc->getArg(1))))
      label(mc->getArg(0));
    return true;
  }
  const auto* r = dyn_cast_or_null<RecoveryExpr>(c->getCallee());
  if (!r) return true;
  auto subs = const_cast<RecoveryExpr*>(r)->subExpressions();
  if (subs.size() != 1 || !subs[0]) return true;
  const auto* dre = dyn_cast<DeclRefExpr>(subs[0]->IgnoreParens());
  if (!dre) return true;
  const QualType t = dre->getType().getCanonicalType();
  if (!t->isArithmeticType()) return true;
  const std::string& text = s_.in->generated->text;
  const std::size_t g = gen(r->getEndLoc());
  if (g == npos || text.compare(g, 5, "train") != 0 ||
      (g + 5 < text.size() &&
       (std::isalnum(static_cast<unsigned char>(text[g + 5])) || text[g + 5] == '_')))
    return true;
  s_.trainRanges.push_back({gen(dre->getBeginLoc()), g});
  const std::string name = dre->getDecl()->getNameAsString();
  const auto* v = dyn_cast<VarDecl>(dre->getDecl());
  if (!v || isa<ParmVarDecl>(v) || !v->isLocalVarDecl() || v->getType()->isReferenceType()) {
    report(
        dre->getBeginLoc(), Severity::Error,
        "'.train()' on '" + name +
            "': only a local variable of type 'double' can be trained "
            "(cesc gives it the type 'ces::tracked_double'); not a parameter, a global, a static "
            "or a reference; compute the value in a local 'double' and train that");
    return true;
  }
  if (!t->isSpecificBuiltinType(BuiltinType::Double)) {
    report(dre->getBeginLoc(), Severity::Error,
           "'.train()' on '" + name + "' of type '" + typeName(dre->getType(), ctx_) +
               "': only a variable of type 'double' can be trained (it becomes "
               "'ces::tracked_double'); declare it 'double'");
    return true;
  }
  if (c->getNumArgs() == 1) label(c->getArg(0));
  if (trained_.insert(v).second) trainedOrder_.push_back(v);
  return true;
}

bool Analyzer::VisitBinaryOperator(BinaryOperator* b) {
  if (b->isAssignmentOp())
    if (const auto* d = dyn_cast<DeclRefExpr>(b->getLHS()->IgnoreParenImpCasts()))
      if (const auto* v = dyn_cast<VarDecl>(d->getDecl())) assigned_.push_back({v, b->getRHS()});
  return true;
}

std::size_t Analyzer::tokenEnd(SourceLocation l) const {
  const std::size_t g = gen(l);
  if (g == npos) return npos;
  return g + Lexer::MeasureTokenLength(sm_.getFileLoc(l), sm_, ctx_.getLangOpts());
}

// Replace generated [gb, ge) (both copied text) by `text`.
bool Analyzer::replace(std::size_t gb, std::size_t ge, std::string text) {
  const Emitted& em = *s_.in->generated;
  if (gb == npos || ge == npos || ge < gb || !em.isCopied(gb)) return false;
  const std::size_t ob = em.toOrigin(gb);
  const std::size_t oe = ge == gb ? ob : em.toOrigin(ge - 1) + 1;
  if (oe < ob || oe - ob != ge - gb) return false;
  s_.insertions.push_back(Insertion{ob, std::move(text), oe - ob});
  return true;
}

void Analyzer::label(const Expr* a) {
  const auto* d = dyn_cast<DeclRefExpr>(a->IgnoreImpCasts());
  if (!d || !isa<VarDecl>(d->getDecl())) return;
  const std::size_t e = tokenEnd(d->getEndLoc());
  replace(e, e, ", \"" + d->getDecl()->getNameAsString() + "\"");
}

// Every conversion prob<T> -> arithmetic in `s` becomes ::ces::expectation(x).
void Analyzer::expectations(const Stmt* s) {
  if (!s) return;
  if (const auto* ec = dyn_cast<ExplicitCastExpr>(s)) {
    if (ec->getType()->isArithmeticType())
      if (const Expr* o = probOperand(ec->getSubExpr())) {
        replace(gen(ec->getBeginLoc()), gen(o->getBeginLoc()), "::ces::expectation(");
        replace(tokenEnd(o->getEndLoc()), tokenEnd(ec->getEndLoc()), ")");
        return;
      }
  } else if (const auto* ic = dyn_cast<ImplicitCastExpr>(s)) {
    if (ic->getCastKind() == CK_UserDefinedConversion && ic->getType()->isArithmeticType())
      if (const Expr* o = probOperand(ic->getSubExpr())) {
        const std::size_t b = gen(o->getBeginLoc());
        replace(b, b, "::ces::expectation(");
        const std::size_t e = tokenEnd(o->getEndLoc());
        replace(e, e, ")");
        return;
      }
  }
  for (const Stmt* c : s->children()) expectations(c);
}

void Analyzer::retype() {
  for (const VarDecl* v : trainedOrder_) {
    const TypeSourceInfo* ts = v->getTypeSourceInfo();
    const SourceRange tr = ts ? ts->getTypeLoc().getSourceRange() : SourceRange();
    if (!replace(gen(tr.getBegin()), tokenEnd(tr.getEnd()), "::ces::tracked_double")) {
      report(v->getLocation(), Severity::Error,
             "'.train()' on '" + v->getNameAsString() +
                 "': cesc cannot rewrite the type of this declaration (written by a macro?); "
                 "declare it 'ces::tracked_double'");
      continue;
    }
    s_.retyped = true;
    if (v->getInit()) expectations(v->getInit());
    for (const auto& [av, rhs] : assigned_)
      if (av == v) expectations(rhs);
  }
}

} // namespace cesc::sema
