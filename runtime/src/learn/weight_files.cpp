// Weight files (spec §5): readable JSON, an integrity check, atomic saves, strict loads.
//
// Format (docs/learning.md has the full description):
//   {
//     "format": "ces-weights",
//     "version": 1,
//     "checksum": "fnv1a64:<16 lowercase hex digits>",
//     "approximators": [
//       { "name": "net", "kind": "twoLayerNeuronet", "shape": [24, 16, 1],
//         "parameters": [ ...shortest round-trip decimal doubles... ] }, ...
//     ]
//   }
// The checksum is 64-bit FNV-1a over a canonical byte stream of the entries (not over the JSON
// text, so that it does not depend on number formatting or white space):
//   u64 number of entries, then per entry in file order:
//   u64 byte length + bytes of the name, u64 byte length + bytes of the kind,
//   u64 number of shape entries + each as u64, u64 number of parameters + each parameter's
//   IEEE-754 binary64 bit pattern as u64; every u64 little-endian.
//
// Saving writes the file atomically (atomic_file.hpp): a reader sees the old file or the new one,
// never a mix. Loading parses and checks everything, then writes all parameters; it only reads
// the file.
#include <ces/approximator.hpp>
#include <ces/error.hpp>

#include <nlohmann/json.hpp>

#include "kernels/fnv1a.hpp"
#include <ces/atomic_file.hpp>

#include <atomic>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace ces {
namespace {

constexpr const char* format_tag = "ces-weights";
constexpr unsigned format_version = 1;
constexpr const char* checksum_prefix = "fnv1a64:";

// ---- checksum ----

class fnv1a64 {
public:
  void bytes(const void* data, std::size_t n) { h_ = detail::fnv1a64_bytes(h_, data, n); }
  void u64(std::uint64_t x) {
    unsigned char b[8];
    for (int k = 0; k < 8; ++k) b[k] = static_cast<unsigned char>(x >> (8 * k));
    bytes(b, 8);
  }
  void text(std::string_view s) {
    u64(s.size());
    bytes(s.data(), s.size());
  }
  std::uint64_t value() const { return h_; }

private:
  std::uint64_t h_ = detail::fnv1a64_basis;
};

struct entry {
  std::string name, kind;
  std::vector<std::size_t> shape;
  std::vector<double> parameters;
};

void hash_entry(fnv1a64& h, std::string_view name, std::string_view kind,
                const std::vector<std::size_t>& shape, std::span<const double> parameters) {
  h.text(name);
  h.text(kind);
  h.u64(shape.size());
  for (std::size_t s : shape) h.u64(s);
  h.u64(parameters.size());
  for (double p : parameters) {
    std::uint64_t bits;
    std::memcpy(&bits, &p, sizeof bits);
    h.u64(bits);
  }
}

std::string checksum_text(std::uint64_t h) {
  static const char digits[] = "0123456789abcdef";
  std::string s = checksum_prefix;
  for (int k = 15; k >= 0; --k) s += digits[(h >> (4 * k)) & 0xf];
  return s;
}

// ---- formatting ----

std::string shape_text(const std::vector<std::size_t>& shape) {
  std::string s = "[";
  for (std::size_t k = 0; k < shape.size(); ++k) s += (k ? ", " : "") + std::to_string(shape[k]);
  return s + "]";
}

// Shortest decimal that reads back to the same double; always with a '.' or an exponent so that
// a JSON reader sees a floating-point number (keeps -0.0 negative).
void append_double(std::string& out, double x) {
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, x);
  std::string_view s(buf, std::size_t(r.ptr - buf));
  out += s;
  if (s.find_first_of(".e") == std::string_view::npos) out += ".0";
}

std::string json_string(const std::string& s, const std::string& what) {
  try {
    return nlohmann::json(s).dump();
  } catch (const nlohmann::json::exception&) {
    throw error("cannot save weights: " + what + " is not valid UTF-8");
  }
}

// ---- file access ----

std::string errno_text(int e) {
  return std::strerror(e);
}

std::string read_file(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    const int e = errno;
    throw error("weight file '" + path + "': cannot be read (" + errno_text(e) + ")");
  }
  struct stat st;
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    throw error("weight file '" + path + "': cannot be read (not a regular file)");
  }
  std::string text;
  char buf[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n == 0) break;
    if (n < 0) {
      if (errno == EINTR) continue;
      const int e = errno;
      ::close(fd);
      throw error("weight file '" + path + "': read error (" + errno_text(e) + ")");
    }
    text.append(buf, std::size_t(n));
  }
  ::close(fd);
  return text;
}

// ---- checks shared by save and load ----

void check_program_list(const std::vector<named_approximator>& fas, const std::string& doing) {
  std::set<std::string> seen;
  for (std::size_t k = 0; k < fas.size(); ++k) {
    if (fas[k].name.empty())
      throw error(doing + ": approximator number " + std::to_string(k + 1) + " has no name");
    if (!fas[k].fa) throw error(doing + ": approximator '" + fas[k].name + "' is null");
    if (!seen.insert(fas[k].name).second)
      throw error(doing + ": the name '" + fas[k].name + "' is given twice");
  }
}

// ---- parsing ----

[[noreturn]] void refuse(const std::string& path, const std::string& what) {
  throw error("weight file '" + path + "': " + what + "; nothing was loaded");
}
[[noreturn]] void refuse(const std::string& path, const std::string& name,
                         const std::string& what) {
  throw error("weight file '" + path + "', approximator '" + name + "': " + what +
              "; nothing was loaded");
}

void only_keys(const nlohmann::json& obj, std::initializer_list<const char*> keys,
               const std::string& path, const std::string& where) {
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    bool known = false;
    for (const char* k : keys) known = known || it.key() == k;
    if (!known) refuse(path, where + "has an unexpected field \"" + it.key() + "\"");
  }
  for (const char* k : keys)
    if (!obj.contains(k)) refuse(path, where + "lacks the field \"" + std::string(k) + "\"");
}

entry parse_entry(const nlohmann::json& j, std::size_t index, const std::string& path) {
  const std::string where = "entry " + std::to_string(index + 1) + " ";
  if (!j.is_object()) refuse(path, where + "is not an object");
  if (j.contains("name") && !j["name"].is_string())
    refuse(path, where + "has a name that is not a string");
  entry e;
  if (j.contains("name")) e.name = j["name"].get<std::string>();
  if (e.name.empty()) refuse(path, where + "has no name (missing or empty \"name\")");
  // From here on, messages name the approximator.
  for (auto it = j.begin(); it != j.end(); ++it)
    if (it.key() != "name" && it.key() != "kind" && it.key() != "shape" && it.key() != "parameters")
      refuse(path, e.name, "unexpected field \"" + it.key() + "\"");
  for (const char* k : {"kind", "shape", "parameters"})
    if (!j.contains(k)) refuse(path, e.name, "the field \"" + std::string(k) + "\" is missing");
  if (!j["kind"].is_string()) refuse(path, e.name, "\"kind\" is not a string");
  e.kind = j["kind"].get<std::string>();
  const auto& shape = j["shape"];
  if (!shape.is_array()) refuse(path, e.name, "\"shape\" is not an array");
  for (std::size_t k = 0; k < shape.size(); ++k) {
    if (!shape[k].is_number_unsigned())
      refuse(path, e.name,
             "shape entry " + std::to_string(k) + " (" + shape[k].dump() +
                 ") is not a whole number >= 0");
    e.shape.push_back(shape[k].get<std::size_t>());
  }
  const auto& params = j["parameters"];
  if (!params.is_array()) refuse(path, e.name, "\"parameters\" is not an array");
  e.parameters.reserve(params.size());
  for (std::size_t k = 0; k < params.size(); ++k) {
    const auto& p = params[k];
    if (!p.is_number())
      refuse(path, e.name,
             "parameter " + std::to_string(k) + " is " + p.dump() + ", not a finite number");
    const double x = p.get<double>();
    if (!std::isfinite(x))
      refuse(path, e.name, "parameter " + std::to_string(k) + " is not a finite number");
    e.parameters.push_back(x);
  }
  return e;
}

// Finds where a parse failed, and in which entry: a second, event-based pass over the text that
// follows the document down to "approximators"[k] and its "name" and "parameters".
class locator final : public nlohmann::json_sax<nlohmann::json> {
public:
  std::size_t position = 0;
  std::string token;
  long entry = -1;     // index into "approximators" of the failure, -1 outside
  std::string name;    // that entry's name, if it came before the failure
  long parameter = -1; // index into its "parameters" of the failure, -1 outside

  bool null() override { return value(); }
  bool boolean(bool) override { return value(); }
  bool number_integer(number_integer_t) override { return value(); }
  bool number_unsigned(number_unsigned_t) override { return value(); }
  bool number_float(number_float_t, const string_t&) override { return value(); }
  bool string(string_t& s) override {
    if (stack_.size() == 3 && key_ == "name") name = s;
    return value();
  }
  bool binary(binary_t&) override { return value(); }
  bool start_object(std::size_t) override { return open('o'); }
  bool end_object() override { return close(); }
  bool start_array(std::size_t) override { return open('a'); }
  bool end_array() override { return close(); }
  bool key(string_t& k) override {
    key_ = k;
    if (stack_.size() == 1) top_key_ = k;
    return true;
  }
  bool parse_error(std::size_t pos, const std::string& last,
                   const nlohmann::json::exception&) override {
    position = pos;
    token = last;
    parameter = in_params_ ? params_seen_ : -1;
    return false;
  }

private:
  bool in_entries() const { return stack_.size() >= 2 && top_key_ == "approximators"; }
  bool value() {
    if (stack_.size() == 4 && in_params_) ++params_seen_;
    return true;
  }
  bool open(char c) {
    value();
    stack_.push_back(c);
    if (stack_.size() == 3 && in_entries()) { // a new entry
      entry = entries_++;
      name.clear();
    }
    if (stack_.size() == 4 && entry >= 0 && key_ == "parameters") {
      in_params_ = true;
      params_seen_ = 0;
    }
    return true;
  }
  bool close() {
    if (stack_.size() == 4) in_params_ = false;
    if (stack_.size() == 3) { // out of the entry again
      entry = -1;
      name.clear();
    }
    stack_.pop_back();
    return true;
  }
  std::vector<char> stack_;
  std::string key_, top_key_;
  bool in_params_ = false;
  long entries_ = 0, params_seen_ = 0;
};

[[noreturn]] void refuse_parse(const std::string& path, const std::string& text,
                               const nlohmann::json::exception& e) {
  if (text.find_first_not_of(" \t\r\n") == std::string::npos) refuse(path, "the file is empty");
  locator loc;
  nlohmann::json::sax_parse(text, &loc);
  std::string what;
  if (e.id == 406) // a number beyond the range of double
    what = (loc.parameter >= 0 ? "parameter " + std::to_string(loc.parameter) : "a number") +
           " is not a finite number ('" + loc.token + "' is too large for a double)";
  else if (loc.position >= text.size())
    what = "the file is truncated (its JSON ends early, after " + std::to_string(text.size()) +
           " bytes)";
  else
    what = std::string("the file is not valid JSON (") + e.what() + ")";
  if (loc.entry >= 0 && !loc.name.empty()) refuse(path, loc.name, what);
  if (loc.entry >= 0) what += " in entry " + std::to_string(loc.entry + 1);
  refuse(path, what);
}

std::vector<entry> parse_file(const std::string& path, const std::string& text) {
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    refuse_parse(path, text, e);
  }
  if (!doc.is_object()) refuse(path, "the file is not a CES weight file (no JSON object)");
  if (!doc.contains("format") || doc["format"] != format_tag)
    refuse(path, "the file is not a CES weight file (\"format\" is not \"ces-weights\")");
  if (!doc.contains("version") || !doc["version"].is_number_unsigned() ||
      doc["version"].get<unsigned long long>() != format_version)
    refuse(path, "unsupported format version " +
                     (doc.contains("version") ? doc["version"].dump() : std::string("(none)")) +
                     " (this runtime reads version " + std::to_string(format_version) + ")");
  only_keys(doc, {"format", "version", "checksum", "approximators"}, path, "the file ");
  if (!doc["checksum"].is_string()) refuse(path, "\"checksum\" is not a string");
  if (!doc["approximators"].is_array()) refuse(path, "\"approximators\" is not an array");

  std::vector<entry> entries;
  std::set<std::string> names;
  const auto& list = doc["approximators"];
  for (std::size_t k = 0; k < list.size(); ++k) {
    entries.push_back(parse_entry(list[k], k, path));
    if (!names.insert(entries.back().name).second)
      refuse(path, entries.back().name, "the name occurs twice in the file");
  }

  fnv1a64 h;
  h.u64(entries.size());
  for (const entry& e : entries) hash_entry(h, e.name, e.kind, e.shape, e.parameters);
  const std::string computed = checksum_text(h.value());
  const std::string stored = doc["checksum"].get<std::string>();
  if (stored != computed)
    refuse(path, "checksum mismatch (the file says " + stored + ", its content gives " + computed +
                     "): the file is damaged or was edited");
  return entries;
}

} // namespace

void save_weights(const std::string& path, const std::vector<named_approximator>& fas) {
  const std::string doing = "cannot save weights to '" + path + "'";
  check_program_list(fas, doing);

  // Everything is checked, and the checksum computed, before the temporary file is created.
  struct prepared {
    std::string name_json, kind_json, shape;
    std::span<const double> p;
  };
  std::vector<prepared> items;
  fnv1a64 h;
  h.u64(fas.size());
  for (const named_approximator& n : fas) {
    const approximator& a = *n.fa;
    const std::string kind = a.kind();
    const std::vector<std::size_t> shape = a.shape();
    const std::span<const double> p = a.parameters();
    if (kind.empty()) throw error(doing + ": approximator '" + n.name + "' has no kind name");
    for (std::size_t i = 0; i < p.size(); ++i)
      if (!std::isfinite(p[i]))
        throw error(doing + ": approximator '" + n.name + "' has parameter " + std::to_string(i) +
                    " = " + (std::isnan(p[i]) ? "nan" : "inf") +
                    " (not finite); the file was not changed");
    hash_entry(h, n.name, kind, shape, p);
    items.push_back({json_string(n.name, "the name '" + n.name + "'"),
                     json_string(kind, "the kind of '" + n.name + "'"), shape_text(shape), p});
  }

  detail::atomic_write_file(path, doing, "weight file", [&](detail::atomic_sink& out) {
    std::string& b = out.buffer();
    b += "{\n";
    b += "  \"format\": \"" + std::string(format_tag) + "\",\n";
    b += "  \"version\": " + std::to_string(format_version) + ",\n";
    b += "  \"checksum\": \"" + checksum_text(h.value()) + "\",\n";
    b += "  \"approximators\": [";
    for (std::size_t k = 0; k < items.size(); ++k) {
      const prepared& e = items[k];
      b += k ? ",\n    {\n" : "\n    {\n";
      b += "      \"name\": " + e.name_json + ",\n";
      b += "      \"kind\": " + e.kind_json + ",\n";
      b += "      \"shape\": " + e.shape + ",\n";
      b += "      \"parameters\": [";
      for (std::size_t i = 0; i < e.p.size(); ++i) {
        b += i == 0 ? "\n        " : (i % 8 == 0 ? ",\n        " : ", ");
        append_double(b, e.p[i]);
        out.maybe_flush();
      }
      b += e.p.empty() ? "]\n    }" : "\n      ]\n    }";
    }
    b += items.empty() ? "]\n" : "\n  ]\n";
    b += "}\n";
  });
}

void load_weights(const std::string& path, const std::vector<named_approximator>& fas) {
  check_program_list(fas, "cannot load weights from '" + path + "'");
  const std::vector<entry> entries = parse_file(path, read_file(path));

  std::map<std::string, const entry*> by_name;
  for (const entry& e : entries) by_name[e.name] = &e;

  // Every mismatch, so that one run shows all of them.
  std::vector<std::string> problems;
  std::vector<const entry*> match(fas.size(), nullptr);
  std::set<std::string> declared;
  for (std::size_t k = 0; k < fas.size(); ++k) {
    const named_approximator& n = fas[k];
    declared.insert(n.name);
    auto it = by_name.find(n.name);
    if (it == by_name.end()) {
      problems.push_back("approximator '" + n.name + "' is missing from the file");
      continue;
    }
    const entry& e = *it->second;
    const std::string kind = n.fa->kind();
    const std::vector<std::size_t> shape = n.fa->shape();
    const std::size_t count = n.fa->parameters().size();
    if (e.kind != kind)
      problems.push_back("approximator '" + n.name + "' is a " + e.kind + " in the file but a " +
                         kind + " in the program");
    else if (e.shape != shape)
      problems.push_back("approximator '" + n.name + "' has shape " + shape_text(e.shape) +
                         " in the file but " + shape_text(shape) + " in the program");
    else if (e.parameters.size() != count)
      problems.push_back("approximator '" + n.name + "' has " +
                         std::to_string(e.parameters.size()) + " parameters in the file but " +
                         std::to_string(count) + " in the program");
    else
      match[k] = &e;
  }
  for (const entry& e : entries)
    if (!declared.count(e.name))
      problems.push_back("the file has an approximator '" + e.name +
                         "' that the program does not declare");
  if (!problems.empty()) {
    std::string msg = "weight file '" + path + "' does not match the program: ";
    for (std::size_t k = 0; k < problems.size(); ++k) msg += (k ? "; " : "") + problems[k];
    throw error(msg + "; nothing was loaded");
  }

  for (std::size_t k = 0; k < fas.size(); ++k) {
    std::span<double> p = fas[k].fa->parameters();
    std::copy(match[k]->parameters.begin(), match[k]->parameters.end(), p.begin());
  }
}

// ---- weight_store: entries claimed one by one (approximator.hpp) ----

struct weight_store::impl {
  std::string path;
  std::vector<entry> entries;
  std::set<std::string> claimed;
};

weight_store::weight_store(const std::string& path) : impl_(std::make_unique<impl>()) {
  impl_->path = path;
  impl_->entries = parse_file(path, read_file(path));
}

weight_store::~weight_store() = default;

const std::string& weight_store::path() const {
  return impl_->path;
}

bool weight_store::find(const std::string& name, std::string& kind,
                        std::vector<std::size_t>& shape) const {
  for (const entry& e : impl_->entries)
    if (e.name == name) {
      kind = e.kind;
      shape = e.shape;
      return true;
    }
  return false;
}

void weight_store::load_into(const std::string& name, approximator& fa) {
  const std::string& path = impl_->path;
  for (const entry& e : impl_->entries) {
    if (e.name != name) continue;
    if (e.kind != fa.kind())
      refuse(path, name, "a " + e.kind + " in the file but a " + fa.kind() + " in the program");
    if (e.shape != fa.shape())
      refuse(path, name,
             "shape " + shape_text(e.shape) + " in the file but " + shape_text(fa.shape()) +
                 " in the program");
    std::span<double> p = fa.parameters();
    if (e.parameters.size() != p.size())
      refuse(path, name,
             std::to_string(e.parameters.size()) + " parameters in the file but " +
                 std::to_string(p.size()) + " in the program");
    std::copy(e.parameters.begin(), e.parameters.end(), p.begin());
    impl_->claimed.insert(name);
    return;
  }
  refuse(path, name, "the file has no approximator of this name (the program declares it)");
}

std::vector<std::string> weight_store::unclaimed() const {
  std::vector<std::string> out;
  for (const entry& e : impl_->entries)
    if (!impl_->claimed.count(e.name)) out.push_back(e.name);
  return out;
}

} // namespace ces
