// The semantic pass's AST visitor and the state of one analysis (private to the sema/ files).
//
// One Analyzer walks the program's declarations once (analyze.cpp). Each feature keeps its
// visitor hooks in its own file:
//   analyze.cpp          the Clang parse, the traversal, what each header name resolves to
//   problock_checks.cpp  header names are variables, outputs modifiable prob<>, no jumps out of
//                        a body, unlisted prob<> variables in a body
//   lift.cpp             an `if` with a prob<> condition becomes a Lift (loops are errors)
//   effects.cpp          the Scan of a lifted statement: what it reads, writes and calls
//   train_rewrite.cpp    `x.train(t)` on a local double: x becomes ces::tracked_double
//   fa_names.cpp         fa<In, Out> declarations get their variable's name
//   replay_points.cpp    the main loop's body starts by registering the variables in scope
//   diagnostics.cpp      Clang's diagnostics and the Analyzer's, merged at .ces locations
#pragma once

#include "../sema.hpp"

#include "clang_ast.hpp"

#include <map>
#include <set>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

namespace cesc::sema {

// The advice closing every message about a probabilistic condition cesc cannot run per draw.
extern const char* const kAdvice;

using GenRanges = std::vector<std::pair<std::size_t, std::size_t>>; // generated [begin, end]

// What one analysis finds, for the diagnostics merge and for translate().
struct State {
  const SemaInput* in = nullptr;
  struct Mine { // a diagnostic of cesc's own, at a .ces offset
    std::size_t origin;
    Severity severity;
    std::string message;
  };
  std::vector<Mine> mine;
  GenRanges conditionRanges; // prob<> conditions: their "to 'bool'" errors are cesc's to report
  std::vector<Lift> lifts;
  GenRanges liftRanges; // lifted statements: their errors are rechecked after lifting
  std::vector<Insertion> insertions;
  GenRanges trainRanges; // `x.train` on a double: x is retyped
  bool retyped = false;
  // per header name: what Clang resolved it to
  struct NameRef {
    int block;
    bool output;
    std::size_t index;
    bool seen = false;
    const clang::ValueDecl* decl = nullptr;
    clang::QualType type;
  };
  std::map<std::size_t, NameRef> names; // generated offset -> name
  std::set<int> badBlocks;              // problocks with a bad header: Clang's errors there drop
};

// Whether a function's body has effects, as far as the scan has got.
enum class Effects { Scanning, None, Some };

class Analyzer : public clang::RecursiveASTVisitor<Analyzer> {
  using Base = clang::RecursiveASTVisitor<Analyzer>;

public:
  Analyzer(State& s, clang::ASTContext& ctx);
  void run();

  // ---- locations ----
  std::size_t gen(clang::SourceLocation l) const {
    if (l.isInvalid()) return npos;
    l = sm_.getFileLoc(l);
    if (sm_.getFileID(l) != sm_.getMainFileID()) return npos;
    return sm_.getFileOffset(l);
  }
  std::size_t origin(clang::SourceLocation l) const {
    const std::size_t g = gen(l);
    return g == npos ? npos : s_.in->generated->toOrigin(g);
  }
  std::size_t tokenEnd(clang::SourceLocation l) const;
  int blockOfLambda(const clang::LambdaExpr* l) const {
    auto it = lambdas_.find(gen(l->getBeginLoc()));
    return it == lambdas_.end() ? -1 : it->second;
  }
  void report(clang::SourceLocation at, Severity sev, std::string msg) {
    s_.mine.push_back(State::Mine{origin(at), sev, std::move(msg)});
  }
  void reportOrigin(std::size_t origin, Severity sev, std::string msg) {
    s_.mine.push_back(State::Mine{origin, sev, std::move(msg)});
  }
  const clang::SourceManager& sourceManager() const { return sm_; }
  bool functionHasEffects(const clang::FunctionDecl* fd, std::string& why); // effects.cpp

  bool shouldVisitTemplateInstantiations() const { return false; }

  // ---- traversal and header names (analyze.cpp) ----
  bool TraverseDecl(clang::Decl* d);
  bool TraverseLambdaExpr(clang::LambdaExpr* l);
  bool VisitDeclRefExpr(clang::DeclRefExpr* e);
  bool VisitMemberExpr(clang::MemberExpr* e);

  // ---- problock checks (problock_checks.cpp) ----
  bool VisitReturnStmt(clang::ReturnStmt* r);
  bool VisitCoreturnStmt(clang::CoreturnStmt* r);

  // ---- lifting (lift.cpp) ----
  bool TraverseIfStmt(clang::IfStmt* s);
  bool TraverseWhileStmt(clang::WhileStmt* s);
  bool TraverseDoStmt(clang::DoStmt* s);
  bool TraverseForStmt(clang::ForStmt* s);

  // ---- .train() (train_rewrite.cpp) ----
  bool VisitCallExpr(clang::CallExpr* c);
  bool VisitBinaryOperator(clang::BinaryOperator* b);

  // ---- fa names (fa_names.cpp) ----
  bool VisitVarDecl(clang::VarDecl* v);

  // ---- the replay point (replay_points.cpp) ----
  bool VisitFunctionDecl(clang::FunctionDecl* fd);

private:
  // problock_checks.cpp
  void leave(clang::SourceLocation at, const std::string& kw);
  void unlisted(const clang::DeclRefExpr* e, const clang::ValueDecl* d, std::size_t g);
  void checkHeaders();
  // lift.cpp
  void condition(const clang::Expr* cond);
  void insideBlock(const clang::Expr* cond, const clang::Expr* pe, const char* kw);
  void loopCondition(clang::Expr* cond, const char* kw);
  void lift(clang::IfStmt* s);
  // replay_points.cpp
  bool registrable(const clang::VarDecl* v) const;
  std::string registration(const clang::VarDecl* v) const;
  void replayPoint(const clang::FunctionDecl* fd);
  // train_rewrite.cpp
  bool replace(std::size_t gb, std::size_t ge, std::string text);
  void label(const clang::Expr* a);
  void expectations(const clang::Stmt* s);
  void retype();

  State& s_;
  clang::ASTContext& ctx_;
  clang::SourceManager& sm_;
  std::unordered_map<std::size_t, int> lambdas_; // generated offset of a problock's lambda
  std::vector<int> contexts_;                    // per enclosing function: its problock, or -1
  std::vector<int> blocks_;                      // enclosing problock bodies
  int lifting_ = 0;                              // depth of lifted `if`s around the traversal
  std::set<std::pair<int, const clang::VarDecl*>> warned_;
  std::map<const clang::FunctionDecl*, Effects> effects_;
  std::map<const clang::FunctionDecl*, std::string> effectWhy_;
  std::set<const clang::VarDecl*> trained_;
  std::vector<const clang::VarDecl*> trainedOrder_;
  std::vector<std::pair<const clang::VarDecl*, const clang::Expr*>> assigned_;
};

} // namespace cesc::sema
