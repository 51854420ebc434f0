// fa names of the semantic pass: `fa<In, Out> name(kind, ...)` becomes
// `fa<In, Out> name(::ces::fa_name{"name"}, kind, ...)`, so that the runtime knows the variable's
// name (weight files, messages). A declaration that already passes a ces::fa_name is left alone.
#include "analyzer.hpp"
#include "ces_types.hpp"

namespace cesc::sema {

using namespace clang;

bool Analyzer::VisitVarDecl(VarDecl* v) {
  if (!isCesClass(v->getType(), "fa") || !v->getInit() || v->getName().empty()) return true;
  const auto* ce = dyn_cast<CXXConstructExpr>(v->getInit()->IgnoreImplicit());
  if (!ce || ce->getParenOrBraceRange().isInvalid()) return true;
  if (ce->getNumArgs() > 0 && isCesClass(ce->getArg(0)->getType(), "fa_name")) return true;
  const std::size_t g = gen(ce->getParenOrBraceRange().getBegin());
  if (g == npos || !s_.in->generated->isCopied(g)) return true;
  s_.insertions.push_back(
      Insertion{s_.in->generated->toOrigin(g) + 1, "::ces::fa_name{\"" + v->getNameAsString() +
                                                       "\"}" + (ce->getNumArgs() ? ", " : "")});
  return true;
}

} // namespace cesc::sema
