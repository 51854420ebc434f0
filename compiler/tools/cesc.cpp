// cesc — the CES -> C++20 compiler driver.
//
//   cesc [options] FILE.ces [-o FILE.cpp | -o -] [-- compiler arguments]
//
// Exit status: 0 translated, 1 a diagnostic error, a bad flag, an unreadable input or an
// unwritable output. The output file is written to a temporary in its directory and renamed, so
// it is either complete or absent.
#include <cesc/cesc.hpp>

#include <CLI/CLI.hpp>
#include <llvm/Support/FileSystem.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <sys/stat.h>
#include <unistd.h>
#include <vector>

namespace {

int fail(const std::string& msg) {
  std::cerr << "cesc: error: " << msg << "\n";
  return 1;
}

// Writes `text` to a temporary file beside `path` (PATH.cesc-XXXXXX, mode 0644) and renames it
// over `path`: a reader sees the old file or the complete new one.
bool writeAtomically(const std::string& path, const std::string& text, std::string& err) {
  std::string tmpl = path + ".cesc-XXXXXX";
  std::vector<char> name(tmpl.begin(), tmpl.end());
  name.push_back('\0');
  const int fd = ::mkstemp(name.data());
  if (fd < 0) {
    err = "cannot write '" + path + "': " + std::strerror(errno);
    return false;
  }
  const std::string tmp(name.data());
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      err = "cannot write '" + path + "': " + std::strerror(errno);
      ::close(fd);
      ::unlink(tmp.c_str());
      return false;
    }
    done += static_cast<std::size_t>(n);
  }
  ::fchmod(fd, 0644);
  if (::close(fd) != 0 || std::rename(tmp.c_str(), path.c_str()) != 0) {
    err = "cannot write '" + path + "': " + std::strerror(errno);
    ::unlink(tmp.c_str());
    return false;
  }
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

  CLI::App app{"cesc: translates a CES program (.ces) into C++20 over the CES runtime",
               "cesc"};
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
    if (output != "-") std::remove(output.c_str());  // never leave a stale translation behind
    return 1;
  }
  if (output == "-") {
    std::cout << r.output;
    std::cout.flush();
    return std::cout ? 0 : fail("cannot write to standard output");
  }
  std::string err;
  if (!writeAtomically(output, r.output, err)) return fail(err);
  return 0;
}
