// Problock checks of the semantic pass: a header lists variables and its outputs are modifiable
// prob<> variables; no `return` or `co_return` leaves a body (break, continue and goto are
// Clang's errors, reworded in diagnostics.cpp); a prob<> variable a body uses but its header
// does not list is warned about once per problock. A problock with a bad header is marked so
// that Clang's errors about it are dropped.
#include "analyzer.hpp"
#include "ces_types.hpp"

namespace cesc::sema {

using namespace clang;

bool Analyzer::VisitReturnStmt(ReturnStmt* r) {
  if (!contexts_.empty() && contexts_.back() >= 0) leave(r->getBeginLoc(), "return");
  return true;
}

bool Analyzer::VisitCoreturnStmt(CoreturnStmt* r) {
  if (!contexts_.empty() && contexts_.back() >= 0) leave(r->getBeginLoc(), "co_return");
  return true;
}

void Analyzer::leave(SourceLocation at, const std::string& kw) {
  report(at, Severity::Error,
         "'" + kw +
             "' cannot leave a problock: its body runs once per joint draw of the "
             "inputs; compute the outputs and let the body end normally");
}

void Analyzer::unlisted(const DeclRefExpr* e, const ValueDecl* d, std::size_t g) {
  const auto* v = dyn_cast<VarDecl>(d);
  if (!v || !isProbType(v->getType())) return;
  const BlockSite& site = s_.in->blocks[static_cast<std::size_t>(blocks_.back())];
  if (g == npos || g <= site.bodyBegin || g >= site.bodyEnd) return;
  const std::size_t dg = gen(v->getLocation());
  if (dg != npos && dg > site.bodyBegin && dg < site.bodyEnd) return; // declared in the body
  if (!warned_.insert({blocks_.back(), v}).second) return;
  report(e->getLocation(), Severity::Warning,
         "prob<> variable '" + v->getNameAsString() + "' is used inside the " + site.keyword +
             " but its header does not list it; it is not drawn per evaluation here (add it "
             "to the header's inputs)");
}

void Analyzer::checkHeaders() {
  for (auto& [g, n] : s_.names) {
    const BlockSite& site = s_.in->blocks[static_cast<std::size_t>(n.block)];
    const std::string& name = n.output ? site.outputText[n.index] : site.inputText[n.index];
    const std::size_t at = s_.in->generated->toOrigin(g);
    const bool variable =
        n.decl && (isa<VarDecl>(n.decl) || isa<FieldDecl>(n.decl) || isa<BindingDecl>(n.decl));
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
                         " must be a prob<> variable, but it has type '" + typeName(n.type, ctx_) +
                         "'");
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

} // namespace cesc::sema
