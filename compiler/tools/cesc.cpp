// cesc — the CES -> C++20 compiler driver.
//
//   cesc [options] FILE.ces [-o FILE.cpp | -o -] [-- compiler arguments]
//
// Exit status: 0 translated, 1 a diagnostic error, a bad flag, an unreadable input or an
// unwritable output. The output file is written to a temporary in its directory and renamed, so
// it is either complete or absent.
#include <cesc/cesc.hpp>

#include <ces/atomic_file.hpp>
#include <ces/error.hpp>

#include <CLI/CLI.hpp>
#include <llvm/Support/FileSystem.h>

#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace {

int fail(const std::string& msg) {
  std::cerr << "cesc: error: " << msg << "\n";
  return 1;
}

// A C++ identifier: what --entry names.
bool isIdentifier(const std::string& s) {
  if (s.empty() || std::isdigit(static_cast<unsigned char>(s[0]))) return false;
  for (char c : s)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_') return false;
  return true;
}

} // namespace

int main(int argc, char** argv) {
  // Everything after the first `--` goes to the C++ front end.
  std::vector<std::string> ours, extra;
  bool rest = false;
  for (int i = 1; i < argc; ++i) {
    if (!rest && std::strcmp(argv[i], "--") == 0) {
      rest = true;
      continue;
    }
    (rest ? extra : ours).push_back(argv[i]);
  }

  CLI::App app{"cesc: translates a CES program (.ces) into C++20 over the CES runtime", "cesc"};
  app.set_version_flag("--version", "cesc 0.1.0 (Clang 14)");
  app.footer("Compiler arguments (-I, -D, ...) for the semantic pass go after `--`.");
  std::string input, output;
  bool noLines = false, lexOnly = false;
  cesc::Options opt;
  app.add_option("input", input, "the .ces file")->required();
  app.add_option("-o,--output", output, "output file ('-' for standard output; default: FILE.cpp)");
  app.add_flag("--no-line-directives", noLines, "do not emit #line directives");
  app.add_flag("--lex-only", lexOnly,
               "only the lexer pass: translate problocks and main, no type checks, no lifting");
  app.add_option("--entry", opt.entry,
                 "name the program's main NAME and emit no main(), for a host that runs it");
  app.add_option("--runtime-include", opt.runtimeInclude, "directory holding ces/ces.hpp");
  app.add_option("--resource-dir", opt.resourceDir, "Clang's resource directory");
  std::vector<std::string> reversed(ours.rbegin(), ours.rend());
  try {
    app.parse(reversed);
  } catch (const CLI::CallForHelp&) {
    std::cout << app.help();
    return 0;
  } catch (const CLI::CallForVersion&) {
    std::cout << "cesc 0.1.0 (Clang 14)\n";
    return 0;
  } catch (const CLI::ParseError& e) {
    return fail(std::string(e.what()) + " (see cesc --help)");
  }
  if (!opt.entry.empty() && (!isIdentifier(opt.entry) || opt.entry == "main"))
    return fail("--entry '" + opt.entry + "': not an identifier other than main");
  opt.lineDirectives = !noLines;
  opt.semantic = !lexOnly;
  opt.extraArgs = extra;
  opt.executablePath = llvm::sys::fs::getMainExecutable(argv[0], reinterpret_cast<void*>(&fail));

  std::ifstream in(input, std::ios::binary);
  if (!in) return fail("cannot read '" + input + "': " + std::strerror(errno));
  std::ostringstream buf;
  buf << in.rdbuf();
  if (in.bad()) return fail("cannot read '" + input + "': " + std::strerror(errno));
  if (output.empty()) {
    output = input;
    if (output.size() > 4 && output.compare(output.size() - 4, 4, ".ces") == 0)
      output.resize(output.size() - 4);
    output += ".cpp";
  }

  const cesc::Result r = cesc::translate(input, input, buf.str(), opt);
  for (const cesc::Diagnostic& d : r.diagnostics) std::cerr << cesc::formatDiagnostic(d);
  if (!r.ok) {
    if (output != "-") std::remove(output.c_str()); // never leave a stale translation behind
    return 1;
  }
  if (output == "-") {
    std::cout << r.output;
    std::cout.flush();
    return std::cout ? 0 : fail("cannot write to standard output");
  }
  try {
    ces::detail::atomic_write_file(output, "cannot write '" + output + "'", "translation",
                                   r.output);
  } catch (const ces::error& e) {
    return fail(e.what());
  }
  return 0;
}
