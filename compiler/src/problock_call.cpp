// Code generation of a problock call: problockCall() (problock_call.hpp).
#include "problock_call.hpp"

namespace cesc {

ProblockCall problockCall(const std::string& keyword, const std::vector<CallName>& inputs,
                          const std::vector<CallName>& outputs, std::size_t anchor) {
  ProblockCall c;
  auto synth = [&](std::string s) { c.pieces.push_back(Piece{std::move(s), false, anchor}); };
  auto name = [&](const CallName& n) {
    c.pieces.push_back(Piece{n.text, n.copied, n.copied ? n.origin : anchor});
  };
  synth("::ces::" + keyword + "(::ces::inputs(");
  for (std::size_t k = 0; k < inputs.size(); ++k) {
    if (k) synth(", ");
    c.inputNames.push_back(c.pieces.size());
    name(inputs[k]);
  }
  synth("), ::ces::outputs(");
  for (std::size_t k = 0; k < outputs.size(); ++k) {
    if (k) synth(", ");
    c.outputNames.push_back(c.pieces.size());
    name(outputs[k]);
  }
  synth("), ");
  c.lambda = c.pieces.size();
  synth("[&](");
  std::size_t n = 0;
  for (const auto* list : {&inputs, &outputs})
    for (const CallName& v : *list) {
      synth(n++ ? ", ::ces::base_t<decltype(" : "::ces::base_t<decltype(");
      name(v);
      synth(")>& ");
      name(v);
    }
  synth(") ");
  return c;
}

std::string joinedText(const std::vector<Piece>& pieces) {
  std::string s;
  for (const Piece& p : pieces) s += p.text;
  return s;
}

} // namespace cesc
