// Type predicates of the semantic pass (ces_types.hpp).
#include "ces_types.hpp"

namespace cesc::sema {

using namespace clang;

namespace {

// Declared directly in the top-level namespace ces (or an inline namespace inside it).
bool inCesNamespace(const Decl* d) {
  const DeclContext* dc = d->getDeclContext();
  while (dc && dc->isInlineNamespace()) dc = dc->getParent();
  const auto* ns = dyn_cast_or_null<NamespaceDecl>(dc);
  return ns && ns->getName() == "ces" && ns->getParent()->getRedeclContext()->isTranslationUnit();
}

} // namespace

bool isCesClass(QualType t, llvm::StringRef name) {
  if (t.isNull()) return false;
  t = t.getNonReferenceType().getCanonicalType();
  const CXXRecordDecl* rd = t->getAsCXXRecordDecl();
  if (!rd || rd->getName() != name) return false;
  return inCesNamespace(rd);
}

bool isProbType(QualType t) {
  if (t.isNull()) return false;
  t = t.getNonReferenceType().getCanonicalType();
  const auto* spec = dyn_cast_or_null<ClassTemplateSpecializationDecl>(t->getAsCXXRecordDecl());
  if (!spec || spec->getName() != "prob") return false;
  return inCesNamespace(spec);
}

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

} // namespace cesc::sema
