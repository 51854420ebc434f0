// The semantic pass's driver: Clang (libtooling, in memory) parses the lexer pass's output and
// one Analyzer walks the program's declarations; this file also resolves the problock headers'
// names (what each one refers to) and tracks which problock body the traversal is in.
//
// What the pass decides with types (each in its own file, analyzer.hpp lists them):
//   * problock headers: every name is a variable; every output is a modifiable prob<> lvalue;
//   * problock bodies: no return/break/continue/goto leaves them; a prob<> variable used in a
//     body but not in its header is warned about;
//   * an `if` (with its else-if chain) outside a problock whose condition has type ces::prob<...>
//     becomes a Lift: the statement is wrapped into a problock whose inputs are the prob<>
//     variables it reads and whose outputs are those it assigns. Such a condition does not
//     compile as plain C++ (prob<bool> has no conversion to bool), and Clang keeps it in the AST
//     as a RecoveryExpr around the prob<> expression: that is how it is recognised, and that one
//     "no viable conversion ... to 'bool'" error is dropped. A branch that changes plain state or
//     calls a function with effects is an error, and so is a loop with such a condition;
//   * `x.train(t)` on a local double retypes x; fa<In, Out> declarations get their names;
//   * every other diagnostic is reported at its .ces location.
#include "analyzer.hpp"
#include "diagnostics.hpp"

namespace cesc {
namespace sema {

using namespace clang;

Analyzer::Analyzer(State& s, ASTContext& ctx) : s_(s), ctx_(ctx), sm_(ctx.getSourceManager()) {
  for (std::size_t b = 0; b < s.in->blocks.size(); ++b) {
    const BlockSite& site = s.in->blocks[b];
    lambdas_[site.lambda] = static_cast<int>(b);
    for (std::size_t k = 0; k < site.inputNames.size(); ++k)
      s.names[site.inputNames[k]] =
          State::NameRef{static_cast<int>(b), false, k, false, nullptr, {}};
    for (std::size_t k = 0; k < site.outputNames.size(); ++k)
      s.names[site.outputNames[k]] =
          State::NameRef{static_cast<int>(b), true, k, false, nullptr, {}};
  }
}

void Analyzer::run() {
  for (Decl* d : ctx_.getTranslationUnitDecl()->decls())
    if (sm_.isWrittenInMainFile(sm_.getFileLoc(d->getLocation()))) TraverseDecl(d);
  checkHeaders();
  retype();
}

bool Analyzer::TraverseDecl(Decl* d) {
  if (d && isa<FunctionDecl>(d)) {
    contexts_.push_back(-1);
    bool r = Base::TraverseDecl(d);
    contexts_.pop_back();
    return r;
  }
  return Base::TraverseDecl(d);
}

bool Analyzer::TraverseLambdaExpr(LambdaExpr* l) {
  const int b = blockOfLambda(l);
  contexts_.push_back(b);
  if (b >= 0) blocks_.push_back(b);
  bool r = Base::TraverseLambdaExpr(l);
  if (b >= 0) blocks_.pop_back();
  contexts_.pop_back();
  return r;
}

bool Analyzer::VisitDeclRefExpr(DeclRefExpr* e) {
  const std::size_t g = gen(e->getLocation());
  auto it = s_.names.find(g);
  if (it != s_.names.end() && !it->second.seen) {
    it->second.seen = true;
    it->second.decl = e->getDecl();
    it->second.type = e->getType();
  }
  if (!blocks_.empty()) unlisted(e, e->getDecl(), g);
  return true;
}

bool Analyzer::VisitMemberExpr(MemberExpr* e) {
  const std::size_t g = gen(e->getMemberLoc());
  auto it = s_.names.find(g);
  if (it != s_.names.end() && !it->second.seen && e->isImplicitAccess()) {
    it->second.seen = true;
    it->second.decl = e->getMemberDecl();
    it->second.type = e->getType();
  }
  return true;
}

namespace {

class Consumer : public ASTConsumer {
public:
  explicit Consumer(State& s) : s_(s) {}
  void HandleTranslationUnit(ASTContext& ctx) override {
    Analyzer a(s_, ctx);
    a.run();
  }

private:
  State& s_;
};

class Action : public ASTFrontendAction {
public:
  explicit Action(State& s) : s_(s) {}
  std::unique_ptr<ASTConsumer> CreateASTConsumer(CompilerInstance&, llvm::StringRef) override {
    return std::make_unique<Consumer>(s_);
  }

private:
  State& s_;
};

} // namespace
} // namespace sema

SemaOutput analyze(const SemaInput& in) {
  sema::State state;
  state.in = &in;
  sema::Collector collector;

  auto overlay =
      llvm::makeIntrusiveRefCnt<llvm::vfs::OverlayFileSystem>(llvm::vfs::getRealFileSystem());
  auto memory = llvm::makeIntrusiveRefCnt<llvm::vfs::InMemoryFileSystem>();
  overlay->pushOverlay(memory);
  memory->addFile(in.virtualPath, 0,
                  llvm::MemoryBuffer::getMemBuffer(in.generated->text, in.virtualPath, true));
  auto files = llvm::makeIntrusiveRefCnt<clang::FileManager>(clang::FileSystemOptions(), overlay);
  std::vector<std::string> argv;
  argv.push_back("cesc");
  argv.insert(argv.end(), in.args.begin(), in.args.end());
  argv.push_back(in.virtualPath);
  clang::tooling::ToolInvocation invocation(argv, std::make_unique<sema::Action>(state),
                                            files.get());
  invocation.setDiagnosticConsumer(&collector);
  const bool ran = invocation.run();

  SemaOutput out;
  sema::mergeDiagnostics(collector.diags, state, ran, out);
  out.lifts = std::move(state.lifts);
  out.insertions = std::move(state.insertions);
  if (state.retyped) out.recheck = true; // the retyped program is parsed again
  return out;
}

} // namespace cesc
