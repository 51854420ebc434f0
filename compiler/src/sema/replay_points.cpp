// The replay point of the semantic pass (docs/debugging.md, "Replaying a run"): the program's
// main loop gets, at the top of its body, one call that lists every variable in scope there,
//
//   for (;;){if (::ces::detail::replay_on && ::ces::detail::replay_step({
//       ::ces::detail::snapshot_of("x", "ces::prob<double>", x)})) { ::ces::replay_stop(); ... }
//
// so that a recording run can save them and a replay restore them (runtime/include/ces/replay.hpp)
// without the programmer listing them, and so forget none.
//
// The main loop: the first top-level `for`/`while`/`do` statement of the program's main whose
// condition is absent or a constant true (the robot loop of Table 1), else main's first
// top-level loop; its body must be a compound statement. The variables: main's locals declared
// at its top level before that loop, the loop's own init variables and the file's globals.
// Left out, because they are not state of their own: constants (the replay's own initialisation
// computes them again from the same seed and flags; a const pointer or std::unique_ptr /
// std::shared_ptr to a mutable object is not one), references, lambdas, and the program's
// flags (ces::program_flag: the command line sets them). A trivially copyable type that holds a
// pointer or reference (an address is not state) is registered as unsupported: the runtime
// refuses to record or replay it, naming it, and a run without the replay flags is unaffected.
#include "analyzer.hpp"
#include "ces_types.hpp"

#include <set>
#include <string>
#include <vector>

namespace cesc::sema {

using namespace clang;

namespace {

bool holdsAddress(QualType t, int depth = 0) {
  t = t.getCanonicalType();
  if (depth > 16) return false;
  if (t->isPointerType() || t->isReferenceType() || t->isMemberPointerType() ||
      t->isBlockPointerType())
    return true;
  if (const ArrayType* a = t->getAsArrayTypeUnsafe())
    return holdsAddress(a->getElementType(), depth + 1);
  if (const auto* rd = t->getAsCXXRecordDecl(); rd && rd->hasDefinition()) {
    for (const FieldDecl* f : rd->fields())
      if (holdsAddress(f->getType(), depth + 1)) return true;
    for (const CXXBaseSpecifier& b : rd->bases())
      if (holdsAddress(b.getType(), depth + 1)) return true;
  }
  return false;
}

// A const pointer or owning smart pointer to a mutable object: the variable is constant, what it
// points to is not (ces-mcl's `std::unique_ptr<laser_robot>`), so it is registered all the same.
bool pointsToMutable(QualType t) {
  t = t.getCanonicalType();
  if (t->isPointerType()) return !t->getPointeeType().isConstQualified();
  if (const auto* sd = dyn_cast_or_null<ClassTemplateSpecializationDecl>(t->getAsCXXRecordDecl()))
    if (sd->isInStdNamespace() &&
        (sd->getName() == "unique_ptr" || sd->getName() == "shared_ptr") &&
        sd->getTemplateArgs().size() >= 1 &&
        sd->getTemplateArgs()[0].getKind() == TemplateArgument::Type)
      return !sd->getTemplateArgs()[0].getAsType().isConstQualified();
  return false;
}

bool constantTrue(const Expr* cond, const ASTContext& ctx) {
  if (!cond) return true;
  bool value = false;
  return !cond->isValueDependent() && cond->EvaluateAsBooleanCondition(value, ctx) && value;
}

const CompoundStmt* loopBody(const Stmt* s, const Expr*& cond) {
  if (const auto* f = dyn_cast<ForStmt>(s)) {
    cond = f->getCond();
    return dyn_cast_or_null<CompoundStmt>(f->getBody());
  }
  if (const auto* w = dyn_cast<WhileStmt>(s)) {
    cond = w->getCond();
    return dyn_cast_or_null<CompoundStmt>(w->getBody());
  }
  if (const auto* d = dyn_cast<DoStmt>(s)) {
    cond = d->getCond();
    return dyn_cast_or_null<CompoundStmt>(d->getBody());
  }
  return nullptr;
}

std::string quoted(const std::string& s) {
  std::string q = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') q += '\\';
    q += c;
  }
  return q + '"';
}

} // namespace

bool Analyzer::registrable(const VarDecl* v) const {
  const QualType t = v->getType();
  if (v->getName().empty() || t->isReferenceType() || v->isConstexpr() ||
      ((t.isConstQualified() || t.isConstant(ctx_)) && !pointsToMutable(t)) ||
      isCesClass(t, "program_flag"))
    return false;
  if (const auto* rd = t->getAsCXXRecordDecl(); rd && rd->isLambda()) return false;
  return !t->isDependentType();
}

std::string Analyzer::registration(const VarDecl* v) const {
  const QualType t = v->getType();
  PrintingPolicy pp(ctx_.getLangOpts());
  pp.SuppressScope = false;
  pp.AnonymousTagLocations = false; // no file path in a snapshot's type names
  const std::string type = t.getCanonicalType().getAsString(pp);
  const bool unsupported = t.isTriviallyCopyableType(ctx_) && holdsAddress(t);
  return std::string("::ces::detail::") + (unsupported ? "snapshot_unsupported(" : "snapshot_of(") +
         quoted(v->getNameAsString()) + ", " + quoted(type) + ", " + v->getNameAsString() + ")";
}

void Analyzer::replayPoint(const FunctionDecl* fd) {
  const auto* body = dyn_cast_or_null<CompoundStmt>(fd->getBody());
  if (!body) return;
  const Stmt* loop = nullptr;
  for (const Stmt* s : body->body()) {
    const Expr* cond = nullptr;
    if (!loopBody(s, cond)) continue;
    if (!loop) loop = s;
    if (constantTrue(cond, ctx_)) {
      loop = s;
      break;
    }
  }
  if (!loop) return;
  std::vector<const VarDecl*> vars;
  std::set<std::string> names;
  auto locals = [&](const Stmt* s) {
    if (const auto* ds = dyn_cast_or_null<DeclStmt>(s))
      for (const Decl* d : ds->decls())
        if (const auto* v = dyn_cast<VarDecl>(d); v && registrable(v)) {
          vars.push_back(v);
          names.insert(v->getNameAsString());
        }
  };
  for (const Stmt* s : body->body()) {
    if (s == loop) break;
    locals(s);
  }
  if (const auto* f = dyn_cast<ForStmt>(loop)) locals(f->getInit());
  // The file's globals declared before main and not hidden by a local of the same name.
  std::vector<const VarDecl*> globals;
  for (const Decl* d : ctx_.getTranslationUnitDecl()->decls())
    if (const auto* v = dyn_cast<VarDecl>(d);
        v && sm_.isWrittenInMainFile(sm_.getFileLoc(v->getLocation())) &&
        sm_.isBeforeInTranslationUnit(v->getLocation(), fd->getLocation()) && registrable(v) &&
        !names.count(v->getNameAsString()))
      globals.push_back(v);
  vars.insert(vars.begin(), globals.begin(), globals.end());
  const Expr* cond = nullptr;
  const CompoundStmt* loopBlock = loopBody(loop, cond);
  const std::size_t g = gen(loopBlock->getLBracLoc());
  if (g == npos || !s_.in->generated->isCopied(g)) return;
  // replay_stop() is called here, not in an inline function of the runtime: a debugger's `up`
  // from it is then this .ces line.
  std::string text = "if (::ces::detail::replay_on && ::ces::detail::replay_step({";
  for (std::size_t k = 0; k < vars.size(); ++k) text += (k ? ", " : "") + registration(vars[k]);
  text += "})) { ::ces::replay_stop(); ::ces::detail::end_replay(); }";
  s_.insertions.push_back(Insertion{s_.in->generated->toOrigin(g) + 1, text});
}

bool Analyzer::VisitFunctionDecl(FunctionDecl* fd) {
  if (fd->doesThisDeclarationHaveABody() && fd->getIdentifier() &&
      fd->getName() == s_.in->userMain && fd->getDeclContext()->isTranslationUnit())
    replayPoint(fd);
  return true;
}

} // namespace cesc::sema
