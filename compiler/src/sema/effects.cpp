// The effects scan of the semantic pass (effects.hpp).
#include "effects.hpp"

#include <set>

namespace cesc::sema {

namespace {

// Functions of the standard library that change nothing but their result (when declared in a
// system header).
bool isPureLibraryName(llvm::StringRef n) {
  static const std::set<std::string> names = {
      "sin",       "cos",       "tan",    "asin",     "acos",     "atan",      "atan2",
      "sinh",      "cosh",      "tanh",   "asinh",    "acosh",    "atanh",     "exp",
      "exp2",      "expm1",     "log",    "log2",     "log10",    "log1p",     "sqrt",
      "cbrt",      "pow",       "fabs",   "abs",      "labs",     "llabs",     "floor",
      "ceil",      "round",     "lround", "llround",  "trunc",    "rint",      "nearbyint",
      "fmod",      "remainder", "hypot",  "fmin",     "fmax",     "fdim",      "fma",
      "copysign",  "isnan",     "isinf",  "isfinite", "isnormal", "signbit",   "min",
      "max",       "clamp",     "move",   "forward",  "size",     "begin",     "end",
      "cbegin",    "cend",      "data",   "empty",    "get",      "make_pair", "make_tuple",
      "to_string", "strlen",    "strcmp", "memcmp",   "toupper",  "tolower",   "isdigit",
      "isalpha",   "isspace"};
  return names.count(n.str()) != 0;
}

} // namespace

Scan::Scan(Analyzer& a, const Stmt* root, bool functionMode, const FunctionDecl* fn)
    : a_(a), functionMode_(functionMode), fn_(fn) {
  const Stmt* range = fn ? fn->getBody() : root;
  begin_ = a.gen(fn ? fn->getBeginLoc() : range->getBeginLoc());
  end_ = a.gen(range->getEndLoc());
}

bool Scan::inside(const Decl* d) const {
  if (const auto* v = dyn_cast<VarDecl>(d))
    if (v->isStaticLocal() || v->hasGlobalStorage()) return false;
  if (fn_) {
    // locals and parameters of the function
    const DeclContext* dc = d->getDeclContext();
    for (; dc; dc = dc->getParent())
      if (dc == fn_) return true;
    return false;
  }
  const std::size_t g = a_.gen(d->getLocation());
  return g != npos && begin_ != npos && end_ != npos && g >= begin_ && g <= end_;
}

void Scan::problem(SourceLocation at, std::string what) {
  problems.push_back(Problem{a_.gen(at), std::move(what)});
}

void Scan::jump(SourceLocation at, const char* kw) {
  problem(at, std::string("contains '") + kw + "', which would leave the problock it runs in");
}

bool Scan::TraverseLambdaExpr(LambdaExpr* l) {
  if (!functionMode_ && a_.blockOfLambda(l) >= 0)
    problem(l->getBeginLoc(), "contains a problock, which cannot be lifted with it");
  ++lambdas_;
  bool r = Base::TraverseLambdaExpr(l);
  --lambdas_;
  return r;
}

bool Scan::VisitDeclRefExpr(DeclRefExpr* e) {
  const auto* v = dyn_cast<VarDecl>(e->getDecl());
  if (!v || functionMode_ || inside(v) || !isProbType(v->getType())) return true;
  if (std::find(reads.begin(), reads.end(), v) == reads.end()) reads.push_back(v);
  return true;
}

bool Scan::VisitGotoStmt(GotoStmt* g) {
  if (functionMode_ || lambdas_ > 0) return true;
  const LabelStmt* target = g->getLabel() ? g->getLabel()->getStmt() : nullptr;
  const std::size_t t = target ? a_.gen(target->getBeginLoc()) : npos;
  if (t == npos || t < begin_ || t > end_) jump(g->getBeginLoc(), "goto");
  return true;
}

void Scan::write(const Expr* e) {
  const Expr* at = e;
  for (;;) {
    e = e->IgnoreParenImpCasts();
    if (const auto* m = dyn_cast<MemberExpr>(e)) {
      if (m->isArrow() && !isa<CXXThisExpr>(m->getBase()->IgnoreParenImpCasts())) {
        problem(at->getBeginLoc(), "changes an object through a pointer");
        return;
      }
      if (isa<CXXThisExpr>(m->getBase()->IgnoreParenImpCasts())) {
        if (functionMode_) {
          problem(at->getBeginLoc(),
                  "changes member '" + m->getMemberDecl()->getNameAsString() + "'");
          return;
        }
        problem(at->getBeginLoc(), "changes member '" + m->getMemberDecl()->getNameAsString() +
                                       "', which is not a prob<> variable of the function");
        return;
      }
      e = m->getBase();
      continue;
    }
    if (const auto* s = dyn_cast<ArraySubscriptExpr>(e)) {
      const Expr* base = s->getBase()->IgnoreParenImpCasts();
      if (base->getType()->isArrayType() || isa<DeclRefExpr>(base)) {
        if (!base->getType()->isArrayType() && base->getType()->isPointerType()) {
          problem(at->getBeginLoc(), "changes an object through a pointer");
          return;
        }
        e = base;
        continue;
      }
      problem(at->getBeginLoc(), "changes an object through a pointer");
      return;
    }
    if (const auto* op = dyn_cast<CXXOperatorCallExpr>(e)) {
      if (op->getOperator() == OO_Subscript || op->getOperator() == OO_Arrow) {
        e = op->getArg(0);
        continue;
      }
    }
    if (const auto* mc = dyn_cast<CXXMemberCallExpr>(e)) {
      // v.at(i) = ...: changes v
      if (const Expr* obj = mc->getImplicitObjectArgument()) {
        e = obj;
        continue;
      }
    }
    if (const auto* u = dyn_cast<UnaryOperator>(e)) {
      if (u->getOpcode() == UO_Deref) {
        problem(at->getBeginLoc(), "changes an object through a pointer");
        return;
      }
      if (u->isIncrementDecrementOp()) {
        e = u->getSubExpr();
        continue;
      }
    }
    if (const auto* mt = dyn_cast<MaterializeTemporaryExpr>(e)) {
      e = mt->getSubExpr();
      continue;
    }
    if (const auto* bt = dyn_cast<CXXBindTemporaryExpr>(e)) {
      e = bt->getSubExpr();
      continue;
    }
    break;
  }
  if (const auto* d = dyn_cast<DeclRefExpr>(e)) {
    if (isa<VarDecl>(d->getDecl())) written(d->getDecl(), at);
    return;
  }
  if (isa<CallExpr>(e) || isa<CXXConstructExpr>(e) || isa<CXXTemporaryObjectExpr>(e) ||
      isa<CXXFunctionalCastExpr>(e) || isa<MaterializeTemporaryExpr>(e))
    return; // a temporary
  problem(at->getBeginLoc(), "changes state outside the statement");
}

void Scan::written(const ValueDecl* d, const Expr* at) {
  if (inside(d)) return;
  const std::string name = d->getNameAsString();
  if (functionMode_) {
    problem(at->getBeginLoc(), "changes '" + name + "'");
    return;
  }
  if (isProbType(d->getType())) {
    if (std::find(writes.begin(), writes.end(), d) == writes.end()) writes.push_back(d);
    return;
  }
  problem(at->getBeginLoc(), "changes '" + name + "', which is not a prob<> variable");
}

bool Scan::allowedCall(const FunctionDecl* fd, std::string& why) {
  if (fd->isOverloadedOperator() ||
      (isa<CXXMethodDecl>(fd) && !cast<CXXMethodDecl>(fd)->isStatic()))
    return true; // their effects are on their (reference) operands, checked at the call
  if (fd->isConstexpr() || fd->hasAttr<PureAttr>() || fd->hasAttr<ConstAttr>()) return true;
  const llvm::StringRef name = fd->getName().empty() ? llvm::StringRef() : fd->getName();
  if (inNamespace(fd, "ces")) return name != "seed" && name != "set_training";
  if (isPureLibraryName(name) && a_.sourceManager().isInSystemHeader(fd->getLocation()))
    return true;
  if (fd->hasBody()) return !a_.functionHasEffects(fd, why);
  return false;
}

bool Scan::VisitCallExpr(CallExpr* c) {
  const FunctionDecl* fd = c->getDirectCallee();
  if (!fd && c->containsErrors()) return true; // see VisitRecoveryExpr
  if (!fd) {
    if (!isa<CXXPseudoDestructorExpr>(c->getCallee()))
      problem(c->getBeginLoc(), "calls a function through a pointer, which may have effects");
    return true;
  }
  // arguments bound to non-const references are changed
  unsigned first = 0;
  const auto* method = dyn_cast<CXXMethodDecl>(fd);
  if (isa<CXXOperatorCallExpr>(c) && method && !method->isStatic()) {
    if (!method->isConst()) write(c->getArg(0));
    first = 1;
  }
  if (const auto* mc = dyn_cast<CXXMemberCallExpr>(c))
    if (method && !method->isConst() && !method->isStatic())
      if (const Expr* obj = mc->getImplicitObjectArgument()) {
        if (obj->getType()->isPointerType() && !isa<CXXThisExpr>(obj->IgnoreParenImpCasts()))
          problem(c->getBeginLoc(), "calls a member function through a pointer");
        else
          write(obj);
      }
  for (unsigned i = first; i < c->getNumArgs(); ++i) {
    const unsigned p = i - first;
    if (p >= fd->getNumParams()) break;
    QualType t = fd->getParamDecl(p)->getType();
    if (t->isLValueReferenceType() && !t.getNonReferenceType().isConstQualified())
      write(c->getArg(i));
  }
  std::string why;
  if (!allowedCall(fd, why))
    problem(c->getBeginLoc(), "calls '" + fd->getQualifiedNameAsString() +
                                  "', which may have effects" +
                                  (why.empty() ? std::string() : " (it " + why + ")"));
  return true;
}

bool Analyzer::functionHasEffects(const FunctionDecl* fd, std::string& why) {
  fd = fd->getDefinition() ? fd->getDefinition() : fd;
  auto it = effects_.find(fd);
  if (it != effects_.end()) {
    why = effectWhy_[fd];
    return it->second == Effects::Some; // Scanning (recursion): assume none
  }
  if (!fd->getBody()) return true;
  effects_[fd] = Effects::Scanning;
  Scan scan(*this, fd->getBody(), true, fd);
  scan.TraverseStmt(fd->getBody());
  const bool has = !scan.problems.empty();
  effects_[fd] = has ? Effects::Some : Effects::None;
  if (has) effectWhy_[fd] = scan.problems.front().what;
  why = effectWhy_[fd];
  return has;
}

} // namespace cesc::sema
