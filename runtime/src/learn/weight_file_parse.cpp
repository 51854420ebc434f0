// Reading a weight file (weight_file_format.hpp): the bytes, the JSON with the position of a
// syntax error, every field of every entry, the checksum. Nothing here changes a parameter.
#include <ces/error.hpp>

#include <nlohmann/json.hpp>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <set>
#include <string>
#include <vector>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "learn/weight_file_format.hpp"

namespace ces::weight_file {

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

} // namespace ces::weight_file
