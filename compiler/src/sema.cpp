// The semantic pass: Clang (libtooling, in memory) parses the lexer pass's output.
//
// What it decides with types:
//   * problock headers: every name is a variable; every output is a modifiable prob<> lvalue;
//   * problock bodies: no return/break/continue/goto leaves them; a prob<> variable used in a
//     body but not in its header is warned about;
//   * an `if` (with its else-if chain) outside a problock whose condition has type ces::prob<...>
//     becomes a Lift: the statement is wrapped into a problock whose inputs are the prob<>
//     variables it reads and whose outputs are those it assigns. Such a condition does not
//     compile as plain C++ (prob<bool> has no conversion to bool), and Clang keeps it in the AST
//     as a RecoveryExpr around the prob<> expression: that is how it is recognised, and that one
//     "no viable conversion ... to 'bool'" error is dropped. A branch that changes plain state or
//     calls a function with effects is an error, and so is a loop with such a condition;
//   * every other diagnostic is reported at its .ces location.
#include "sema.hpp"

#include <clang/AST/ASTConsumer.h>
#include <clang/AST/ASTContext.h>
#include <clang/AST/ExprCXX.h>
#include <clang/AST/RecursiveASTVisitor.h>
#include <clang/Basic/DiagnosticIDs.h>
#include <clang/Basic/DiagnosticSema.h>
#include <clang/Basic/FileManager.h>
#include <clang/Basic/SourceManager.h>
#include <clang/Frontend/CompilerInstance.h>
#include <clang/Frontend/FrontendAction.h>
#include <clang/Lex/Lexer.h>
#include <clang/Tooling/Tooling.h>
#include <llvm/Support/MemoryBuffer.h>
#include <llvm/Support/VirtualFileSystem.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <map>
#include <set>
#include <unordered_map>

namespace cesc {
namespace {

using namespace clang;

const char* const kAdvice =
    "decide on a plain value instead, e.g. 'if (P(cond) > 0.5)' or a conversion such as "
    "'double(x) > 0.5'";

// ---- diagnostics as Clang reports them ----
struct RawDiag {
  Severity severity = Severity::Error;
  unsigned id = 0;
  std::string message;
  bool inMain = false;
  std::size_t gen = npos;  // offset in the generated text (inMain)
  std::string file;        // otherwise
  unsigned line = 0, column = 0;
  std::string sourceLine;
};

class Collector : public DiagnosticConsumer {
public:
  std::vector<RawDiag> diags;

  void HandleDiagnostic(DiagnosticsEngine::Level level, const clang::Diagnostic& info) override {
    DiagnosticConsumer::HandleDiagnostic(level, info);
    RawDiag d;
    switch (level) {
    case DiagnosticsEngine::Ignored: return;
    case DiagnosticsEngine::Note: d.severity = Severity::Note; break;
    case DiagnosticsEngine::Remark:
    case DiagnosticsEngine::Warning: d.severity = Severity::Warning; break;
    case DiagnosticsEngine::Error: d.severity = Severity::Error; break;
    case DiagnosticsEngine::Fatal: d.severity = Severity::Fatal; break;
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
};

// ---- shared state of one analysis ----
struct State {
  const SemaInput* in = nullptr;
  struct Mine {
    std::size_t origin;
    Severity severity;
    std::string message;
  };
  std::vector<Mine> mine;
  std::vector<std::pair<std::size_t, std::size_t>> conditionRanges;  // generated offsets
  std::vector<Lift> lifts;
  std::vector<std::pair<std::size_t, std::size_t>> liftRanges;  // generated offsets
  std::vector<Insertion> insertions;
  std::vector<std::pair<std::size_t, std::size_t>> trainRanges;  // generated: `x.train` on a double
  bool retyped = false;
  // per header name: what Clang resolved it to
  struct NameRef {
    int block;
    bool output;
    std::size_t index;
    bool seen = false;
    const ValueDecl* decl = nullptr;
    QualType type;
  };
  std::map<std::size_t, NameRef> names;  // generated offset -> name
  std::set<int> badBlocks;
};

// A class template specialization ces::NAME<...> (or the class ces::NAME).
bool isCesClass(QualType t, llvm::StringRef name) {
  if (t.isNull()) return false;
  t = t.getNonReferenceType().getCanonicalType();
  const CXXRecordDecl* rd = t->getAsCXXRecordDecl();
  if (!rd || rd->getName() != name) return false;
  const DeclContext* dc = rd->getDeclContext();
  while (dc && dc->isInlineNamespace()) dc = dc->getParent();
  const auto* ns = dyn_cast_or_null<NamespaceDecl>(dc);
  return ns && ns->getName() == "ces" && ns->getParent()->getRedeclContext()->isTranslationUnit();
}

bool isProbType(QualType t) {
  if (t.isNull()) return false;
  t = t.getNonReferenceType().getCanonicalType();
  const auto* spec = dyn_cast_or_null<ClassTemplateSpecializationDecl>(t->getAsCXXRecordDecl());
  if (!spec || spec->getName() != "prob") return false;
  const DeclContext* dc = spec->getDeclContext();
  while (dc && dc->isInlineNamespace()) dc = dc->getParent();
  const auto* ns = dyn_cast_or_null<NamespaceDecl>(dc);
  return ns && ns->getName() == "ces" && ns->getParent()->getRedeclContext()->isTranslationUnit();
}

// The prob<> expression under a condition Clang could not convert to bool (or null).
const Expr* probCondition(const Expr* e) {
  while (e) {
    e = e->IgnoreParens();
    if (const auto* c = dyn_cast<ExprWithCleanups>(e)) {
      e = c->getSubExpr();
    } else if (const auto* r = dyn_cast<RecoveryExpr>(e)) {
      auto subs = const_cast<RecoveryExpr*>(r)->subExpressions();
      if (subs.size() != 1) return nullptr;
      e = subs[0];
    } else if (const auto* i = dyn_cast<ImplicitCastExpr>(e)) {
      e = i->getSubExpr();
    } else if (const auto* b = dyn_cast<CXXBindTemporaryExpr>(e)) {
      e = b->getSubExpr();
    } else if (const auto* m = dyn_cast<MaterializeTemporaryExpr>(e)) {
      e = m->getSubExpr();
    } else {
      break;
    }
  }
  return e && isProbType(e->getType()) ? e : nullptr;
}

std::string typeName(QualType t, const ASTContext& ctx) {
  PrintingPolicy pp(ctx.getLangOpts());
  pp.SuppressScope = false;
  return t.getNonReferenceType().getCanonicalType().getAsString(pp);
}

bool inNamespace(const Decl* d, llvm::StringRef name) {
  for (const DeclContext* dc = d->getDeclContext(); dc; dc = dc->getParent())
    if (const auto* ns = dyn_cast<NamespaceDecl>(dc))
      if (ns->getName() == name && ns->getParent()->getRedeclContext()->isTranslationUnit())
        return true;
  return false;
}

bool isPureLibraryName(llvm::StringRef n) {
  static const std::set<std::string> names = {
      "sin", "cos", "tan", "asin", "acos", "atan", "atan2", "sinh", "cosh", "tanh", "asinh",
      "acosh", "atanh", "exp", "exp2", "expm1", "log", "log2", "log10", "log1p", "sqrt", "cbrt",
      "pow", "fabs", "abs", "labs", "llabs", "floor", "ceil", "round", "lround", "llround",
      "trunc", "rint", "nearbyint", "fmod", "remainder", "hypot", "fmin", "fmax", "fdim", "fma",
      "copysign", "isnan", "isinf", "isfinite", "isnormal", "signbit", "min", "max", "clamp",
      "move", "forward", "size", "begin", "end", "cbegin", "cend", "data", "empty", "get",
      "make_pair", "make_tuple", "to_string", "strlen", "strcmp", "memcmp", "toupper",
      "tolower", "isdigit", "isalpha", "isspace"};
  return names.count(n.str()) != 0;
}

class Analyzer;

// Scans one lifted `if` statement (or, in function mode, the body of a function it calls) for
// what it reads and changes.
class Scan : public RecursiveASTVisitor<Scan> {
  using Base = RecursiveASTVisitor<Scan>;

public:
  Scan(Analyzer& a, const Stmt* root, bool functionMode, const FunctionDecl* fn = nullptr);
  std::vector<const ValueDecl*> reads, writes;
  struct Problem {
    std::size_t gen;
    std::string what;  // "changes 'n', which is not a prob<> variable" ...
  };
  std::vector<Problem> problems;

  bool TraverseLambdaExpr(LambdaExpr* l);
  bool TraverseWhileStmt(WhileStmt* s) { return loop([&] { return Base::TraverseWhileStmt(s); }); }
  bool TraverseForStmt(ForStmt* s) { return loop([&] { return Base::TraverseForStmt(s); }); }
  bool TraverseDoStmt(DoStmt* s) { return loop([&] { return Base::TraverseDoStmt(s); }); }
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
  bool VisitMemberExpr(MemberExpr* e);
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
    if (functionMode_ || probCondition(r)) return true;  // a prob<> condition: only read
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
    if (!functionMode_ && lambdas_ == 0 && loops_ == 0 && switches_ == 0) jump(s->getBeginLoc(), "break");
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
  const Stmt* root_;
  bool functionMode_;
  const FunctionDecl* fn_;
  std::size_t begin_ = 0, end_ = 0;
  int loops_ = 0, switches_ = 0, lambdas_ = 0;
};

class Analyzer : public RecursiveASTVisitor<Analyzer> {
  using Base = RecursiveASTVisitor<Analyzer>;

public:
  Analyzer(State& s, ASTContext& ctx) : s_(s), ctx_(ctx), sm_(ctx.getSourceManager()) {
    for (std::size_t b = 0; b < s.in->blocks.size(); ++b) {
      const BlockSite& site = s.in->blocks[b];
      lambdas_[site.lambda] = static_cast<int>(b);
      for (std::size_t k = 0; k < site.inputNames.size(); ++k)
        s.names[site.inputNames[k]] = State::NameRef{static_cast<int>(b), false, k, false, nullptr, {}};
      for (std::size_t k = 0; k < site.outputNames.size(); ++k)
        s.names[site.outputNames[k]] = State::NameRef{static_cast<int>(b), true, k, false, nullptr, {}};
    }
  }

  void run() {
    for (Decl* d : ctx_.getTranslationUnitDecl()->decls())
      if (sm_.isWrittenInMainFile(sm_.getFileLoc(d->getLocation()))) TraverseDecl(d);
    checkHeaders();
    retype();
  }

  std::size_t gen(SourceLocation l) const {
    if (l.isInvalid()) return npos;
    l = sm_.getFileLoc(l);
    if (sm_.getFileID(l) != sm_.getMainFileID()) return npos;
    return sm_.getFileOffset(l);
  }
  std::size_t origin(SourceLocation l) const {
    const std::size_t g = gen(l);
    return g == npos ? npos : s_.in->generated->toOrigin(g);
  }
  int blockOfLambda(const LambdaExpr* l) const {
    auto it = lambdas_.find(gen(l->getBeginLoc()));
    return it == lambdas_.end() ? -1 : it->second;
  }
  void report(SourceLocation at, Severity sev, std::string msg) {
    s_.mine.push_back(State::Mine{origin(at), sev, std::move(msg)});
  }
  void reportOrigin(std::size_t origin, Severity sev, std::string msg) {
    s_.mine.push_back(State::Mine{origin, sev, std::move(msg)});
  }
  ASTContext& context() { return ctx_; }
  const SourceManager& sourceManager() const { return sm_; }
  bool functionHasEffects(const FunctionDecl* fd, std::string& why);

  bool shouldVisitTemplateInstantiations() const { return false; }

  bool TraverseDecl(Decl* d) {
    if (d && isa<FunctionDecl>(d)) {
      contexts_.push_back(-1);
      bool r = Base::TraverseDecl(d);
      contexts_.pop_back();
      return r;
    }
    return Base::TraverseDecl(d);
  }
  bool TraverseLambdaExpr(LambdaExpr* l) {
    const int b = blockOfLambda(l);
    contexts_.push_back(b);
    if (b >= 0) blocks_.push_back(b);
    bool r = Base::TraverseLambdaExpr(l);
    if (b >= 0) blocks_.pop_back();
    contexts_.pop_back();
    return r;
  }

  bool VisitDeclRefExpr(DeclRefExpr* e) {
    const std::size_t g = gen(e->getLocation());
    auto it = s_.names.find(g);
    if (it != s_.names.end() && !it->second.seen) {
      it->second.seen = true;
      it->second.decl = e->getDecl();
      it->second.type = e->getType();
    }
    if (!blocks_.empty()) unlisted(e, e->getDecl(), g);
    return true;
  }
  bool VisitMemberExpr(MemberExpr* e) {
    const std::size_t g = gen(e->getMemberLoc());
    auto it = s_.names.find(g);
    if (it != s_.names.end() && !it->second.seen && e->isImplicitAccess()) {
      it->second.seen = true;
      it->second.decl = e->getMemberDecl();
      it->second.type = e->getType();
    }
    return true;
  }

  // ---- .train() (spec §5) ----
  // `x.train(t)` on a local double: Clang says "member reference base type 'double' is not a
  // structure or union" and keeps a CallExpr whose callee is a RecoveryExpr around `x`. Such a
  // variable gets the type ces::tracked_double; the prob<> conversions in its initialiser and in
  // the expressions assigned to it become ces::expectation(). A plain-variable target is passed
  // as the label, for tracked and prob<> train calls alike.
  bool VisitCallExpr(CallExpr* c) {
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
        (g + 5 < text.size() && (std::isalnum(static_cast<unsigned char>(text[g + 5])) || text[g + 5] == '_')))
      return true;
    s_.trainRanges.push_back({gen(dre->getBeginLoc()), g});
    const std::string name = dre->getDecl()->getNameAsString();
    const auto* v = dyn_cast<VarDecl>(dre->getDecl());
    if (!v || isa<ParmVarDecl>(v) || !v->isLocalVarDecl() || v->getType()->isReferenceType()) {
      report(dre->getBeginLoc(), Severity::Error,
             "'.train()' on '" + name + "': only a local variable of type 'double' can be trained "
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
  bool VisitBinaryOperator(BinaryOperator* b) {
    if (b->isAssignmentOp())
      if (const auto* d = dyn_cast<DeclRefExpr>(b->getLHS()->IgnoreParenImpCasts()))
        if (const auto* v = dyn_cast<VarDecl>(d->getDecl())) assigned_.push_back({v, b->getRHS()});
    return true;
  }
  std::size_t tokenEnd(SourceLocation l) const {
    const std::size_t g = gen(l);
    if (g == npos) return npos;
    return g + Lexer::MeasureTokenLength(sm_.getFileLoc(l), sm_, ctx_.getLangOpts());
  }
  // Replace generated [gb, ge) (both copied text) by `text`.
  bool replace(std::size_t gb, std::size_t ge, std::string text) {
    const Emitted& em = *s_.in->generated;
    if (gb == npos || ge == npos || ge < gb || !em.isCopied(gb)) return false;
    const std::size_t ob = em.toOrigin(gb);
    const std::size_t oe = ge == gb ? ob : em.toOrigin(ge - 1) + 1;
    if (oe < ob || oe - ob != ge - gb) return false;
    s_.insertions.push_back(Insertion{ob, std::move(text), oe - ob});
    return true;
  }
  void label(const Expr* a) {
    const auto* d = dyn_cast<DeclRefExpr>(a->IgnoreImpCasts());
    if (!d || !isa<VarDecl>(d->getDecl())) return;
    const std::size_t e = tokenEnd(d->getEndLoc());
    replace(e, e, ", \"" + d->getDecl()->getNameAsString() + "\"");
  }
  static const Expr* probOperand(const Expr* e) {
    e = e->IgnoreImplicit();
    if (const auto* mc = dyn_cast<CXXMemberCallExpr>(e))
      if (isa_and_nonnull<CXXConversionDecl>(mc->getMethodDecl()) && mc->getImplicitObjectArgument() &&
          isProbType(mc->getImplicitObjectArgument()->getType()))
        return mc->getImplicitObjectArgument()->IgnoreImplicit();
    return nullptr;
  }
  // Every conversion prob<T> -> arithmetic in `s` becomes ::ces::expectation(x).
  void expectations(const Stmt* s) {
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
  void retype() {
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
  std::set<const VarDecl*> trained_;
  std::vector<const VarDecl*> trainedOrder_;
  std::vector<std::pair<const VarDecl*, const Expr*>> assigned_;

  // fa<In, Out> name(kind, ...): the runtime gets the variable's name (weight files, messages).
  bool VisitVarDecl(VarDecl* v) {
    if (!isCesClass(v->getType(), "fa") || !v->getInit() || v->getName().empty()) return true;
    const auto* ce = dyn_cast<CXXConstructExpr>(v->getInit()->IgnoreImplicit());
    if (!ce || ce->getParenOrBraceRange().isInvalid()) return true;
    if (ce->getNumArgs() > 0 && isCesClass(ce->getArg(0)->getType(), "fa_name")) return true;
    const std::size_t g = gen(ce->getParenOrBraceRange().getBegin());
    if (g == npos || !s_.in->generated->isCopied(g)) return true;
    s_.insertions.push_back(Insertion{s_.in->generated->toOrigin(g) + 1,
                                      "::ces::fa_name{\"" + v->getNameAsString() + "\"}" +
                                          (ce->getNumArgs() ? ", " : "")});
    return true;
  }

  bool VisitReturnStmt(ReturnStmt* r) {
    if (!contexts_.empty() && contexts_.back() >= 0) leave(r->getBeginLoc(), "return");
    return true;
  }
  bool VisitCoreturnStmt(CoreturnStmt* r) {
    if (!contexts_.empty() && contexts_.back() >= 0) leave(r->getBeginLoc(), "co_return");
    return true;
  }

  bool TraverseIfStmt(IfStmt* s) {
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
  bool TraverseWhileStmt(WhileStmt* s) {
    loopCondition(s->getCond(), "while");
    return Base::TraverseWhileStmt(s);
  }
  bool TraverseDoStmt(DoStmt* s) {
    loopCondition(s->getCond(), "do-while");
    return Base::TraverseDoStmt(s);
  }
  bool TraverseForStmt(ForStmt* s) {
    loopCondition(s->getCond(), "for");
    return Base::TraverseForStmt(s);
  }

private:
  void leave(SourceLocation at, const std::string& kw) {
    report(at, Severity::Error,
           "'" + kw + "' cannot leave a problock: its body runs once per joint draw of the "
           "inputs; compute the outputs and let the body end normally");
  }
  void condition(const Expr* cond) {
    const std::size_t b = gen(cond->getBeginLoc()), e = gen(cond->getEndLoc());
    if (b != npos && e != npos) s_.conditionRanges.emplace_back(b, e);
  }
  void insideBlock(const Expr* cond, const Expr* pe, const char* kw) {
    report(cond->getBeginLoc(), Severity::Error,
           std::string("the condition of this '") + kw + "' has type '" +
               typeName(pe->getType(), ctx_) +
               "' inside a problock body; list its prob<> variables in the problock's header "
               "so that they are plain values here, or " + kAdvice);
  }
  void loopCondition(Expr* cond, const char* kw) {
    const Expr* pe = cond ? probCondition(cond) : nullptr;
    if (!pe) return;
    condition(cond);
    if (lifting_ > 0) return;  // plain once the enclosing if is lifted
    if (!blocks_.empty()) {
      insideBlock(cond, pe, kw);
      return;
    }
    report(cond->getBeginLoc(), Severity::Error,
           std::string("the condition of this '") + kw + "' loop has type '" +
               typeName(pe->getType(), ctx_) +
               "', which has no truth value: a loop cannot run once per draw; " + kAdvice);
  }
  void unlisted(const DeclRefExpr* e, const ValueDecl* d, std::size_t g) {
    const auto* v = dyn_cast<VarDecl>(d);
    if (!v || !isProbType(v->getType())) return;
    const BlockSite& site = s_.in->blocks[static_cast<std::size_t>(blocks_.back())];
    if (g == npos || g <= site.bodyBegin || g >= site.bodyEnd) return;
    const std::size_t dg = gen(v->getLocation());
    if (dg != npos && dg > site.bodyBegin && dg < site.bodyEnd) return;  // declared in the body
    if (!warned_.insert({blocks_.back(), v}).second) return;
    report(e->getLocation(), Severity::Warning,
           "prob<> variable '" + v->getNameAsString() + "' is used inside the " + site.keyword +
               " but its header does not list it; it is not drawn per evaluation here (add it "
               "to the header's inputs)");
  }
  void lift(IfStmt* s);
  void checkHeaders();

  State& s_;
  ASTContext& ctx_;
  SourceManager& sm_;
  std::unordered_map<std::size_t, int> lambdas_;
  std::vector<int> contexts_;  // per enclosing function: its problock, or -1
  std::vector<int> blocks_;    // enclosing problock bodies
  int lifting_ = 0;
  std::set<std::pair<int, const VarDecl*>> warned_;
  std::map<const FunctionDecl*, int> effects_;  // 0 in progress, 1 none, 2 effects
  std::map<const FunctionDecl*, std::string> effectWhy_;
};

// ---- Scan ----
Scan::Scan(Analyzer& a, const Stmt* root, bool functionMode, const FunctionDecl* fn)
    : a_(a), root_(root), functionMode_(functionMode), fn_(fn) {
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

bool Scan::VisitMemberExpr(MemberExpr* e) {
  (void)e;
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
          problem(at->getBeginLoc(), "changes member '" + m->getMemberDecl()->getNameAsString() + "'");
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
    return;  // a temporary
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
  if (fd->isOverloadedOperator() || (isa<CXXMethodDecl>(fd) && !cast<CXXMethodDecl>(fd)->isStatic()))
    return true;  // their effects are on their (reference) operands, checked at the call
  if (fd->isConstexpr() || fd->hasAttr<PureAttr>() || fd->hasAttr<ConstAttr>()) return true;
  const llvm::StringRef name = fd->getName().empty() ? llvm::StringRef() : fd->getName();
  if (inNamespace(fd, "ces")) return name != "seed" && name != "set_training";
  if (isPureLibraryName(name) && a_.sourceManager().isInSystemHeader(fd->getLocation())) return true;
  if (fd->hasBody()) return !a_.functionHasEffects(fd, why);
  return false;
}

bool Scan::VisitCallExpr(CallExpr* c) {
  const FunctionDecl* fd = c->getDirectCallee();
  if (!fd && c->containsErrors()) return true;  // see VisitRecoveryExpr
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
    if (t->isLValueReferenceType() && !t.getNonReferenceType().isConstQualified()) write(c->getArg(i));
  }
  std::string why;
  if (!allowedCall(fd, why))
    problem(c->getBeginLoc(), "calls '" + fd->getQualifiedNameAsString() + "', which may have effects" +
                                  (why.empty() ? std::string() : " (it " + why + ")"));
  return true;
}

bool Analyzer::functionHasEffects(const FunctionDecl* fd, std::string& why) {
  fd = fd->getDefinition() ? fd->getDefinition() : fd;
  auto it = effects_.find(fd);
  if (it != effects_.end()) {
    why = effectWhy_[fd];
    return it->second == 2;  // in progress (recursion): assume none
  }
  if (!fd->getBody()) return true;
  effects_[fd] = 0;
  Scan scan(*this, fd->getBody(), true, fd);
  scan.TraverseStmt(fd->getBody());
  const bool has = !scan.problems.empty();
  effects_[fd] = has ? 2 : 1;
  if (has) effectWhy_[fd] = scan.problems.front().what;
  why = effectWhy_[fd];
  return has;
}

// The statement's end: its last token, and the ';' that ends an expression statement.
static bool needsSemicolon(const Stmt* s) {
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

void Analyzer::lift(IfStmt* s) {
  const Emitted& g = *s_.in->generated;
  const std::size_t gb = gen(s->getBeginLoc());
  if (gb == npos || !g.isCopied(gb) || s->getBeginLoc().isMacroID()) {
    report(s->getBeginLoc(), Severity::Error,
           std::string("this 'if' has a probabilistic condition but comes from a macro, so cesc "
                       "cannot run it per draw; ") + kAdvice);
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
           std::string("cesc cannot find the end of this 'if' with a probabilistic condition; ") + kAdvice);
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

void Analyzer::checkHeaders() {
  for (auto& [g, n] : s_.names) {
    const BlockSite& site = s_.in->blocks[static_cast<std::size_t>(n.block)];
    const std::string& name = n.output ? site.outputText[n.index] : site.inputText[n.index];
    const std::size_t at = s_.in->generated->toOrigin(g);
    const bool variable = n.decl && (isa<VarDecl>(n.decl) || isa<FieldDecl>(n.decl) ||
                                     isa<BindingDecl>(n.decl));
    if (!variable) {
      std::string what = "is not declared";
      if (n.decl) {
        if (isa<FunctionDecl>(n.decl))
          what = "is a function";
        else if (isa<EnumConstantDecl>(n.decl))
          what = "is an enumerator";
        else
          what = "is not a variable";
      } else if (n.seen) {
        what = "is not a variable";
      }
      reportOrigin(at, Severity::Error,
                   "'" + name + "' " + what + "; a " + site.keyword +
                       " header lists variables: (inputs; outputs)");
      s_.badBlocks.insert(n.block);
      continue;
    }
    if (n.output) {
      if (!isProbType(n.type)) {
        reportOrigin(at, Severity::Error,
                     "output '" + name + "' of a " + site.keyword +
                         " must be a prob<> variable, but it has type '" +
                         typeName(n.type, ctx_) + "'");
        s_.badBlocks.insert(n.block);
      } else if (n.type.getNonReferenceType().isConstQualified()) {
        reportOrigin(at, Severity::Error,
                     "output '" + name + "' of a " + site.keyword +
                         " must be a modifiable prob<> variable, but it is const");
        s_.badBlocks.insert(n.block);
      }
    }
  }
}

class Consumer : public ASTConsumer {
public:
  explicit Consumer(State& s) : s_(s) {}
  void HandleTranslationUnit(ASTContext& ctx) override {
    Analyzer a(s_, ctx);
    a.run();
  }

private:
  State& s_;
};

class Action : public ASTFrontendAction {
public:
  explicit Action(State& s) : s_(s) {}
  std::unique_ptr<ASTConsumer> CreateASTConsumer(CompilerInstance&, llvm::StringRef) override {
    return std::make_unique<Consumer>(s_);
  }

private:
  State& s_;
};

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
    while (i > 0 && (t[i - 1] == ' ' || t[i - 1] == '\t' || t[i - 1] == '\n' || t[i - 1] == '\r')) --i;
  };
  skip();
  if (i == 0 || t[i - 1] != '(') return false;
  --i;
  skip();
  return i >= 5 && t.compare(i - 5, 5, "while") == 0;
}

bool contains(const std::vector<std::pair<std::size_t, std::size_t>>& rs, std::size_t g) {
  for (const auto& [b, e] : rs)
    if (g >= b && g <= e) return true;
  return false;
}

} // namespace

SemaOutput analyze(const SemaInput& in) {
  State state;
  state.in = &in;
  Collector collector;

  auto overlay = llvm::makeIntrusiveRefCnt<llvm::vfs::OverlayFileSystem>(llvm::vfs::getRealFileSystem());
  auto memory = llvm::makeIntrusiveRefCnt<llvm::vfs::InMemoryFileSystem>();
  overlay->pushOverlay(memory);
  memory->addFile(in.virtualPath, 0,
                  llvm::MemoryBuffer::getMemBuffer(in.generated->text, in.virtualPath, true));
  auto files = llvm::makeIntrusiveRefCnt<FileManager>(FileSystemOptions(), overlay);
  std::vector<std::string> argv;
  argv.push_back("cesc");
  argv.insert(argv.end(), in.args.begin(), in.args.end());
  argv.push_back(in.virtualPath);
  tooling::ToolInvocation invocation(argv, std::make_unique<Action>(state), files.get());
  invocation.setDiagnosticConsumer(&collector);
  const bool ran = invocation.run();
  if (std::getenv("CESC_DEBUG"))
    for (const RawDiag& r : collector.diags)
      llvm::errs() << "raw: " << int(r.severity) << " main=" << r.inMain << " gen=" << r.gen << " " << r.file << ":" << r.line << " " << r.message << "\n";

  // ---- merge Clang's diagnostics and cesc's own, at .ces locations ----
  SemaOutput out;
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
  for (const RawDiag& r : collector.diags) {
    if (r.severity == Severity::Note) {
      if (dropping || groups.empty()) continue;
    } else {
      dropping = false;
    }
    Diagnostic d;
    std::size_t origin = npos;
    if (r.inMain) {
      origin = gen.toOrigin(r.gen);
      if (r.severity != Severity::Note) {
        const bool boolConversion = r.message.find("to 'bool'") != std::string::npos;
        if ((boolConversion && contains(state.conditionRanges, r.gen)) ||
            (origin != npos && inBadHeader(origin))) {
          dropping = true;
          continue;
        }
        if (r.message.rfind("member reference base type", 0) == 0 &&
            contains(state.trainRanges, r.gen)) {
          dropping = true;  // `x.train(t)` on a double: x becomes a ces::tracked_double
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
        if (afterWhileParen(gen.text, r.gen)) msg = "the condition of this 'do-while' loop has type '" + probTypeIn(r.message) + "', which has no truth value: a loop cannot run once per draw";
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
          msg = "'continue' cannot leave a problock: its body runs once per joint draw of the inputs";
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
  const bool fatal = std::any_of(collector.diags.begin(), collector.diags.end(),
                                 [](const RawDiag& r) { return r.severity == Severity::Fatal; });
  if (fatal) state.mine.clear();  // the AST is incomplete after a fatal error
  for (const State::Mine& m : state.mine)
    groups.push_back(Group{m.origin == npos ? 0 : m.origin, {makeDiagnostic(src, m.origin, m.severity, m.message)}});
  std::stable_sort(groups.begin(), groups.end(),
                   [](const Group& a, const Group& b) { return a.key < b.key; });
  for (Group& g : groups)
    for (Diagnostic& d : g.ds) out.diagnostics.push_back(std::move(d));
  if (!ran && collector.diags.empty())
    out.diagnostics.push_back(Diagnostic{Severity::Error, "the C++ front end failed", src.name(), 0, 0, {}});
  out.lifts = std::move(state.lifts);
  out.insertions = std::move(state.insertions);
  if (state.retyped) out.recheck = true;  // the retyped program is parsed again
  return out;
}

} // namespace cesc
