// Type predicates of the semantic pass: which Clang types and declarations are the runtime's.
#pragma once

#include "clang_ast.hpp"

#include <string>

namespace cesc::sema {

// A class template specialization ces::NAME<...> (or the class ces::NAME).
bool isCesClass(clang::QualType t, llvm::StringRef name);

// ces::prob<...>, through references and aliases.
bool isProbType(clang::QualType t);

// The prob<> expression under a condition Clang could not convert to bool (or null).
const clang::Expr* probCondition(const clang::Expr* e);

// The canonical spelling of a type, with its namespaces, for messages.
std::string typeName(clang::QualType t, const clang::ASTContext& ctx);

// Whether `d` is declared (at any depth) in the top-level namespace `name`.
bool inNamespace(const clang::Decl* d, llvm::StringRef name);

} // namespace cesc::sema
