// SourceText and the diagnostic format.
#include <cesc/cesc.hpp>

#include <algorithm>

namespace cesc {

SourceText::SourceText(std::string name, std::string text)
    : name_(std::move(name)), text_(std::move(text)) {
  starts_.push_back(0);
  for (std::size_t i = 0; i < text_.size(); ++i)
    if (text_[i] == '\n') starts_.push_back(i + 1);
}

unsigned SourceText::line(std::size_t offset) const {
  auto it = std::upper_bound(starts_.begin(), starts_.end(), offset);
  return static_cast<unsigned>(it - starts_.begin());
}

unsigned SourceText::column(std::size_t offset) const {
  return static_cast<unsigned>(offset - starts_[line(offset) - 1] + 1);
}

std::size_t SourceText::lineStart(unsigned line) const {
  if (line == 0 || line > starts_.size()) return text_.size();
  return starts_[line - 1];
}

std::string_view SourceText::lineText(unsigned line) const {
  if (line == 0 || line > starts_.size()) return {};
  std::size_t b = starts_[line - 1];
  std::size_t e = line < starts_.size() ? starts_[line] - 1 : text_.size();
  if (e > b && text_[e - 1] == '\r') --e;
  return std::string_view(text_).substr(b, e - b);
}

static const char* severityName(Severity s) {
  switch (s) {
  case Severity::Note:
    return "note";
  case Severity::Warning:
    return "warning";
  case Severity::Error:
    return "error";
  case Severity::Fatal:
    return "fatal error";
  }
  return "error";
}

std::string formatDiagnostic(const Diagnostic& d) {
  std::string out;
  if (!d.file.empty()) {
    out += d.file;
    if (d.line) {
      out += ':' + std::to_string(d.line);
      if (d.column) out += ':' + std::to_string(d.column);
    }
    out += ": ";
  } else {
    out += "cesc: ";
  }
  out += severityName(d.severity);
  out += ": ";
  out += d.message;
  out += '\n';
  if (d.line && d.column) {
    out += d.sourceLine;
    out += '\n';
    std::string caret;
    for (unsigned i = 1; i < d.column && i - 1 < d.sourceLine.size(); ++i)
      caret += d.sourceLine[i - 1] == '\t' ? '\t' : ' ';
    caret += '^';
    out += caret;
    out += '\n';
  }
  return out;
}

Diagnostic makeDiagnostic(const SourceText& src, std::size_t offset, Severity s, std::string msg) {
  Diagnostic d;
  d.severity = s;
  d.message = std::move(msg);
  d.file = src.name();
  if (offset != npos) {
    offset = std::min(offset, src.text().size());
    d.line = src.line(offset);
    d.column = src.column(offset);
    d.sourceLine = std::string(src.lineText(d.line));
  }
  return d;
}

bool hasErrors(const std::vector<Diagnostic>& ds) {
  return std::any_of(ds.begin(), ds.end(), [](const Diagnostic& d) {
    return d.severity == Severity::Error || d.severity == Severity::Fatal;
  });
}

bool LexResult::ok() const {
  return std::none_of(messages.begin(), messages.end(),
                      [](const LocatedMessage& m) { return m.severity >= Severity::Error; });
}

} // namespace cesc
