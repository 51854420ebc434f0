// libFuzzer target: the whole cesc pipeline in process (lexer pass, emitter, Clang semantic pass,
// lifting, second emit), as `cesc FILE.ces -o -` runs it.
//
// Each input is parsed by Clang together with <ces/ces.hpp>. To make that affordable the runtime
// header is given as a precompiled header when CESC_FUZZ_PCH names one (the CMake target builds
// it next to the fuzzer from a snapshot of the runtime headers, CESC_FUZZ_RUNTIME_INCLUDE, and the
// CTest/CI run passes both); the prelude's #include is then a no-op.
// Checked besides "no crash": a failed translation has an error diagnostic, and every diagnostic
// located in the .ces file has a line and column inside it.
#include <cesc/cesc.hpp>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace {
cesc::Options gOptions;
bool gVerbose = false; // CESC_FUZZ_VERBOSE=1: print each result (to check the setup)

[[noreturn]] void violated(const char* what, unsigned line) {
  std::fprintf(stderr, "cesc_fuzz_translate: invariant violated: %s (line %u)\n", what, line);
  std::abort();
}
} // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  gOptions.semantic = true;
  gOptions.lineDirectives = true;
  if (const char* pch = std::getenv("CESC_FUZZ_PCH"); pch && *pch)
    gOptions.extraArgs = {"-include-pch", pch};
  // the headers the PCH was built from (a snapshot, see CMakeLists.txt)
  if (const char* inc = std::getenv("CESC_FUZZ_RUNTIME_INCLUDE"); inc && *inc)
    gOptions.runtimeInclude = inc;
  gVerbose = std::getenv("CESC_FUZZ_VERBOSE") != nullptr;
  // A setup that refuses everything (a stale precompiled header, headers not found) would fuzz
  // nothing but the error path: check that a correct program translates.
  const cesc::Result r = cesc::translate(
      "setup.ces", "/tmp/cesc-fuzz/setup.ces",
      "int main() {\n  prob<int> x = {{1, 0.5}, {2, 0.5}};\n  if (x > 1) x = 3;\n}\n", gOptions);
  if (!r.ok) {
    std::fprintf(stderr,
                 "cesc_fuzz_translate: a correct program does not translate; setup broken:\n");
    for (const cesc::Diagnostic& d : r.diagnostics)
      std::fputs(cesc::formatDiagnostic(d).c_str(), stderr);
    std::exit(2);
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 4096) return 0; // each input is a Clang parse: keep them small
  const std::string text(reinterpret_cast<const char*>(data), size);
  const cesc::Result r = cesc::translate("fuzz.ces", "/tmp/cesc-fuzz/fuzz.ces", text, gOptions);
  if (!r.ok && !cesc::hasErrors(r.diagnostics)) violated("failed without an error diagnostic", 0);
  if (r.ok && r.output.empty()) violated("succeeded with no output", 0);
  if (gVerbose) {
    std::fprintf(stderr, "cesc_fuzz_translate: %s, %zu bytes out\n",
                 r.ok ? "translated" : "refused", r.output.size());
    for (const cesc::Diagnostic& d : r.diagnostics)
      std::fputs(cesc::formatDiagnostic(d).c_str(), stderr);
  }
  const cesc::SourceText src("fuzz.ces", text);
  for (const cesc::Diagnostic& d : r.diagnostics) {
    if (d.file != "fuzz.ces" || d.line == 0) continue;
    if (d.line > src.lineCount()) violated("diagnostic line outside the file", d.line);
    if (d.column > src.lineText(d.line).size() + 2)
      violated("diagnostic column outside its line", d.line);
  }
  return 0;
}
