// The lexer pass and the emitter on their own: no CompilerInstance is created here.
#include <catch2/catch.hpp>

#include <cesc/cesc.hpp>

#include <string>

using cesc::lexPass;

namespace {
std::string lexOnly(const std::string& text, bool lines = false) {
  cesc::SourceText src("t.ces", text);
  cesc::LexResult lex = lexPass(src.text());
  REQUIRE(lex.ok());
  cesc::LexEdits le = cesc::makeLexEdits(src, lex);
  cesc::EmitOptions eo;
  eo.lineDirectives = lines;
  eo.lineFileName = "t.ces";
  return cesc::emit(src, le.edits, eo).text;
}
std::string firstError(const std::string& text) {
  cesc::LexResult lex = lexPass(text);
  REQUIRE(!lex.ok());
  return lex.messages.front().message;
}
} // namespace

TEST_CASE("a problock header is parsed into inputs, outputs and its body") {
  const std::string t = "void f() { problock (x, y; z) { z = x + y; } }";
  cesc::LexResult r = lexPass(t);
  REQUIRE(r.ok());
  REQUIRE(r.problocks.size() == 1);
  const auto& b = r.problocks[0];
  CHECK(b.keyword == "problock");
  REQUIRE(b.inputs.size() == 2);
  CHECK(b.inputs[0].name == "x");
  CHECK(b.inputs[1].name == "y");
  CHECK(t.substr(b.inputs[1].offset, 1) == "y");
  REQUIRE(b.outputs.size() == 1);
  CHECK(b.outputs[0].name == "z");
  CHECK(t[b.openBrace] == '{');
  CHECK(t[b.closeBrace] == '}');
  CHECK(t.substr(b.openBrace, b.closeBrace - b.openBrace + 1) == "{ z = x + y; }");
  CHECK(b.parent == -1);
}

TEST_CASE("probloop is the same construct, and inputs may be empty") {
  cesc::LexResult r = lexPass("void f() { probloop (; z) { z = 1; } }");
  REQUIRE(r.ok());
  REQUIRE(r.problocks.size() == 1);
  CHECK(r.problocks[0].keyword == "probloop");
  CHECK(r.problocks[0].inputs.empty());
}

TEST_CASE("nested problocks know their parent") {
  cesc::LexResult r = lexPass("void f() { problock (a; b) { problock (c; d) { d = c; } b = a; } }");
  REQUIRE(r.ok());
  REQUIRE(r.problocks.size() == 2);
  CHECK(r.problocks[1].parent == 0);
  CHECK(r.problocks[0].closeBrace > r.problocks[1].closeBrace);
}

TEST_CASE("the keywords inside comments, strings, raw strings and macros are not problocks") {
  const std::string t = R"src(
// problock (a; b) {
/* probloop (a; b) { */
#define P problock (a; b) {
#define Q \
  probloop (a; b) {
const char* s = "problock (a; b) {";
const char* r = R"x(problock (a; b) { )" })x";
char c = '{';
int my_problock = t.problock(1) + ces::problock(2) + obj->probloop(3);
int problock(int);
)src";
  cesc::LexResult r = lexPass(t);
  CHECK(r.ok());
  CHECK(r.problocks.empty());
}

TEST_CASE("braces in strings and comments inside a body do not end it") {
  const std::string t =
      "void f() { problock (a; b) { const char* s = \"}\"; /* } */ b = '}'; } int after; }";
  cesc::LexResult r = lexPass(t);
  REQUIRE(r.ok());
  REQUIRE(r.problocks.size() == 1);
  CHECK(t.substr(r.problocks[0].closeBrace + 1, 11) == " int after;");
}

TEST_CASE("malformed headers are diagnosed at the offending token") {
  CHECK(firstError("void f() { problock (x, y) { } }")
            .find("needs ';' between its inputs and its outputs") != std::string::npos);
  CHECK(firstError("void f() { problock (x;) { } }").find("at least one output") !=
        std::string::npos);
  CHECK(firstError("void f() { problock (x, x; y) { } }")
            .find("'x' is listed twice among the problock's inputs") != std::string::npos);
  CHECK(firstError("void f() { problock (x; y, y) { } }")
            .find("'y' is listed twice among the problock's outputs") != std::string::npos);
  CHECK(
      firstError("void f() { problock (a.b; y) { } }").find("only variable names can be listed") !=
      std::string::npos);
  CHECK(firstError("void f() { problock (x; y) y = x; }").find("expected '{'") !=
        std::string::npos);
  CHECK(firstError("void f() { problock (x; y; z) { } }").find("more than one ';'") !=
        std::string::npos);
  CHECK(firstError("void f() { problock (int; y) { } }").find("'int' is not a variable name") !=
        std::string::npos);
  CHECK(firstError("void f() { problock (x; y) { ").find("never closed") != std::string::npos);
  cesc::LexResult r = lexPass("void f() {\n  problock (x, y) { } }");
  REQUIRE(!r.ok());
  CHECK(r.messages[0].offset == std::string("void f() {\n  problock (x, y").size());
}

TEST_CASE("an input that is also an output is one parameter, emitted as an output") {
  const std::string out = lexOnly("void f() { problock (x, y; y) { y = x; } }");
  CHECK(
      out.find(
          "::ces::problock(::ces::inputs(x), ::ces::outputs(y), [&](::ces::base_t<decltype(x)>& x, "
          "::ces::base_t<decltype(y)>& y) { y = x; });") != std::string::npos);
}

TEST_CASE("the body is copied as written and lines stay in step") {
  const std::string in =
      "void f() {\n  probloop (a, b;\n            c) {\n    c = a; // keep me\n  }\n  int k;\n}\n";
  const std::string out = lexOnly(in, true);
  CHECK(out.rfind("#line 1 \"t.ces\"\n", 0) == 0);
  CHECK(out.find("::ces::probloop(::ces::inputs(a, b), ::ces::outputs(c), [&](") !=
        std::string::npos);
  CHECK(out.find("    c = a; // keep me\n  });\n  int k;\n}\n") != std::string::npos);
  // the body's line is line 4 of the .ces file, and line 5 of the output (after #line 1)
  std::size_t pos = out.find("    c = a;");
  CHECK(std::count(out.begin(), out.begin() + static_cast<long>(pos), '\n') == 4);
}

TEST_CASE("main is renamed, gets `int` when written as in the paper, and returns 0") {
  cesc::LexResult r = lexPass("#include <x>\nmain(){\n  int k = 0;\n}\n");
  REQUIRE(r.main.found);
  CHECK(r.main.needsReturnType);
  CHECK_FALSE(r.main.hasParameters);
  const std::string out = lexOnly("main(){\n  int k = 0;\n}\n");
  CHECK(out == "int ces_user_main(){\n  int k = 0; return 0;\n}\n");
  cesc::LexResult a = lexPass("int main(int argc, char** argv) { return argc; }");
  REQUIRE(a.main.found);
  CHECK(a.main.hasParameters);
  CHECK_FALSE(a.main.needsReturnType);
  cesc::LexResult v = lexPass("int main(void) { }");
  CHECK_FALSE(v.main.hasParameters);
  // not the program's main: members, qualified names, nested scopes
  CHECK_FALSE(lexPass("struct S { int main() { return 0; } };").main.found);
  CHECK_FALSE(lexPass("int x = obj.main();").main.found);
  CHECK_FALSE(lexPass("namespace n { int main() { return 0; } }").main.found);
}

TEST_CASE("the source map leads generated offsets back to the .ces file") {
  const std::string in = "void f() { problock (x; y) { y = x; } }";
  cesc::SourceText src("t.ces", in);
  cesc::LexResult lex = lexPass(in);
  cesc::LexEdits le = cesc::makeLexEdits(src, lex);
  cesc::EmitOptions eo;
  eo.lineDirectives = false;
  cesc::Emitted e = cesc::emit(src, le.edits, eo);
  const std::size_t body = e.text.find("y = x;");
  REQUIRE(body != std::string::npos);
  CHECK(e.toOrigin(body) == in.find("y = x;"));
  CHECK(e.isCopied(body));
  // the synthesized call maps to the keyword
  CHECK(e.toOrigin(e.text.find("::ces::problock")) == in.find("problock"));
  CHECK_FALSE(e.isCopied(e.text.find("::ces::problock")));
  // the header names in inputs()/outputs() map to where they are written
  const auto& offs = e.pieceOffsets[le.headerEdit[0]];
  CHECK(e.toOrigin(offs[le.pieces[0].inputNames[0]]) == in.find("x;"));
  CHECK(e.toOrigin(offs[le.pieces[0].outputNames[0]]) == in.find("y)"));
}

TEST_CASE("diagnostics are formatted as Clang does") {
  cesc::SourceText src("a.ces", "int x;\n  problock (x y) {}\n");
  cesc::Diagnostic d =
      cesc::makeDiagnostic(src, src.text().find("y)"), cesc::Severity::Error, "bad");
  CHECK(cesc::formatDiagnostic(d) ==
        "a.ces:2:15: error: bad\n  problock (x y) {}\n              ^\n");
}

// Found by the mutation test (docs/reliability.md): a truncated main got its `return 0;` at the
// start of the file and Clang's errors pointed at text cesc had put there.
TEST_CASE("an unclosed main is reported at its '{', and gets nothing inserted") {
  const std::string t = "#include <x>\nmain(){\n  int k = 0;\n";
  cesc::LexResult r = lexPass(t);
  REQUIRE(!r.ok());
  REQUIRE(r.messages.size() == 1);
  CHECK(r.messages[0].message == "the body of main is never closed: expected '}'");
  CHECK(r.messages[0].offset == t.find('{'));
  // with an unclosed problock inside it, both are reported, in source order
  cesc::LexResult b = lexPass("int main() {\n  problock (x; y) {\n");
  REQUIRE(b.messages.size() == 2);
  CHECK(b.messages[0].message.find("body of main is never closed") != std::string::npos);
  CHECK(b.messages[1].message.find("body of this problock is never closed") != std::string::npos);
  // a closed main is not affected
  CHECK(lexPass("main(){ int k; }").ok());
}

TEST_CASE("a problock where main's body should be is not taken for main's body") {
  const std::string t = "int main() problock (a; b) { b = a; }\n";
  cesc::LexResult r = lexPass(t);
  REQUIRE(r.ok());
  REQUIRE(r.main.found);
  CHECK_FALSE(r.main.hasBody);
  // so no `return 0;` is inserted anywhere (in particular not at the start of the file)
  const std::string out = lexOnly(t);
  CHECK(out.find("return 0;") == std::string::npos);
  CHECK(out.rfind("int ces_user_main() ::ces::problock(", 0) == 0);
}

TEST_CASE("a brace after a line splice is found at the brace itself") {
  // Found by the lexer pass's fuzzer: the token after `\` at the end of a line starts at the
  // backslash in the raw lexer; the edits must replace the brace, not the backslash.
  const std::string t = "int main() {\n  problock (; y) { y = 1; \\\n}\n\\\r\n}\n";
  cesc::LexResult r = lexPass(t);
  REQUIRE(r.ok());
  REQUIRE(r.main.found);
  REQUIRE(r.problocks.size() == 1);
  CHECK(t[r.problocks[0].closeBrace] == '}');
  CHECK(r.problocks[0].closeBrace == t.find("}\n\\\r"));
  CHECK(t[r.main.closeBrace] == '}');
  CHECK(r.main.closeBrace == t.rfind('}'));
  const std::string out = lexOnly(t);
  CHECK(out.find("}); \\\n") == std::string::npos); // the backslash is kept where it was
  CHECK(out.find("\\\n});") != std::string::npos);
}

TEST_CASE("every line end Clang splices at is a splice: CR alone, LF CR, white space before it") {
  // Clang's lexer ends a line at '\n' or '\r' and takes "\r\n" or "\n\r" as one end; spaces,
  // tabs, form feeds and vertical tabs may stand between the backslash and it.
  for (const std::string splice : {"\\\r", "\\\n\r", "\\\r\n", "\\ \t\f\v\n", "\\\r\\\n"}) {
    const std::string t =
        "int main() {\n  problock (; y) { y = 1; " + splice + "}\n" + splice + "}\n";
    CAPTURE(splice);
    cesc::LexResult r = lexPass(t);
    REQUIRE(r.ok());
    REQUIRE(r.problocks.size() == 1);
    CHECK(r.problocks[0].closeBrace == t.find("}\n"));
    REQUIRE(r.main.found);
    CHECK(r.main.closeBrace == t.rfind('}'));
  }
}
