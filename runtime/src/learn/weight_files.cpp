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
#include <ces/atomic_file.hpp>
#include <ces/error.hpp>

#include <nlohmann/json.hpp>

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

#include "learn/weight_file_format.hpp"

namespace ces {
namespace {

using namespace weight_file;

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
