// Diagnostics of the semantic pass: Clang's as it reports them, then merged with cesc's own and
// moved to their .ces locations.
#pragma once

#include "analyzer.hpp"

#include <string>
#include <vector>

namespace cesc::sema {

// A diagnostic as Clang reports it: in the generated text (inMain) or in an included file.
struct RawDiag {
  Severity severity = Severity::Error;
  unsigned id = 0;
  std::string message;
  bool inMain = false;
  std::size_t gen = npos; // offset in the generated text (inMain)
  std::string file;       // otherwise
  unsigned line = 0, column = 0;
  std::string sourceLine;
};

class Collector : public clang::DiagnosticConsumer {
public:
  std::vector<RawDiag> diags;
  void HandleDiagnostic(clang::DiagnosticsEngine::Level level,
                        const clang::Diagnostic& info) override;
};

// Clang's diagnostics and the analysis's own, in .ces order, into out.diagnostics; sets
// out.recheck when errors inside lifted statements were set aside. `ran`: whether the front end
// ran at all.
void mergeDiagnostics(const std::vector<RawDiag>& raw, State& state, bool ran, SemaOutput& out);

} // namespace cesc::sema
