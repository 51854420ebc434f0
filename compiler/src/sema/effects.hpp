// The effects scan of the semantic pass: what a lifted `if` statement reads and changes, and
// whether anything it runs has effects a per-draw evaluation must not have (plain state changed,
// memory allocated, a jump out, a call through a pointer or to a function with effects). In
// function mode the same scan decides whether a called function has effects.
#pragma once

#include "analyzer.hpp"
#include "ces_types.hpp"

#include <algorithm>
#include <string>
#include <vector>

namespace cesc::sema {

using namespace clang;

// Scans one lifted `if` statement (or, in function mode, the body of a function it calls) for
// what it reads and changes.
class Scan : public RecursiveASTVisitor<Scan> {
  using Base = RecursiveASTVisitor<Scan>;

public:
  // functionMode: `root` is the body of `fn`, a function a lifted statement calls.
  Scan(Analyzer& a, const Stmt* root, bool functionMode, const FunctionDecl* fn = nullptr);
  std::vector<const ValueDecl*> reads, writes;
  struct Problem {
    std::size_t gen;
    std::string what; // "changes 'n', which is not a prob<> variable" ...
  };
  std::vector<Problem> problems;

  bool TraverseLambdaExpr(LambdaExpr* l);
  bool TraverseWhileStmt(WhileStmt* s) {
    return loop([&] { return Base::TraverseWhileStmt(s); });
  }
  bool TraverseForStmt(ForStmt* s) {
    return loop([&] { return Base::TraverseForStmt(s); });
  }
  bool TraverseDoStmt(DoStmt* s) {
    return loop([&] { return Base::TraverseDoStmt(s); });
  }
  bool TraverseCXXForRangeStmt(CXXForRangeStmt* s) {
    return loop([&] { return Base::TraverseCXXForRangeStmt(s); });
  }
  bool TraverseSwitchStmt(SwitchStmt* s) {
    ++switches_;
    bool r = Base::TraverseSwitchStmt(s);
    --switches_;
    return r;
  }
  bool VisitDeclRefExpr(DeclRefExpr* e);
  bool VisitBinaryOperator(BinaryOperator* b) {
    if (b->isAssignmentOp()) write(b->getLHS());
    return true;
  }
  bool VisitUnaryOperator(UnaryOperator* u) {
    if (u->isIncrementDecrementOp() || u->getOpcode() == UO_AddrOf) write(u->getSubExpr());
    return true;
  }
  bool VisitCallExpr(CallExpr* c);
  // Code that does not compile before lifting (a member of the base type called on a prob<>
  // variable, ...): every prob<> variable in it counts as assigned, so that it is an output.
  bool VisitRecoveryExpr(RecoveryExpr* r) {
    if (functionMode_ || probCondition(r)) return true; // a prob<> condition: only read
    struct Refs : RecursiveASTVisitor<Refs> {
      std::vector<const VarDecl*> vars;
      bool VisitDeclRefExpr(DeclRefExpr* d) {
        if (const auto* v = dyn_cast<VarDecl>(d->getDecl())) vars.push_back(v);
        return true;
      }
    } refs;
    refs.TraverseStmt(r);
    for (const VarDecl* v : refs.vars)
      if (!inside(v) && isProbType(v->getType()) &&
          std::find(writes.begin(), writes.end(), v) == writes.end())
        writes.push_back(v);
    return true;
  }
  bool VisitCXXNewExpr(CXXNewExpr* e) {
    problem(e->getBeginLoc(), "allocates memory with 'new'");
    return true;
  }
  bool VisitCXXDeleteExpr(CXXDeleteExpr* e) {
    problem(e->getBeginLoc(), "frees memory with 'delete'");
    return true;
  }
  bool VisitReturnStmt(ReturnStmt* r) {
    if (!functionMode_ && lambdas_ == 0) jump(r->getBeginLoc(), "return");
    return true;
  }
  bool VisitBreakStmt(BreakStmt* s) {
    if (!functionMode_ && lambdas_ == 0 && loops_ == 0 && switches_ == 0)
      jump(s->getBeginLoc(), "break");
    return true;
  }
  bool VisitContinueStmt(ContinueStmt* s) {
    if (!functionMode_ && lambdas_ == 0 && loops_ == 0) jump(s->getBeginLoc(), "continue");
    return true;
  }
  bool VisitGotoStmt(GotoStmt* g);

  bool inside(const Decl* d) const;

private:
  template <class F>
  bool loop(F f) {
    ++loops_;
    bool r = f();
    --loops_;
    return r;
  }
  void problem(SourceLocation at, std::string what);
  void jump(SourceLocation at, const char* kw);
  void write(const Expr* e);
  void written(const ValueDecl* d, const Expr* at);
  bool allowedCall(const FunctionDecl* fd, std::string& why);

  Analyzer& a_;
  bool functionMode_;
  const FunctionDecl* fn_;
  std::size_t begin_ = 0, end_ = 0;
  int loops_ = 0, switches_ = 0, lambdas_ = 0;
};

} // namespace cesc::sema
