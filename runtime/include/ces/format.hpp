// Printing prob<T> with fmt and iostreams.
//
// Exact values print as the paper writes them: {{0, 0.4}, {6, 0.12}, {7, 0.48}} — atoms sorted
// (where T is ordered), values in fmt's shortest form, probabilities with 12 significant digits
// so that the rounding of a product (0.6 * 0.2) does not show. Sampled values print a summary:
// {mean: 0.5, sd: 0.29, samples: 1000} (for vectors the elementwise mean; for other types only
// the count).
#pragma once

#include <ces/observe.hpp>
#include <ces/prob.hpp>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <ostream>
#include <string>
#include <type_traits>

namespace ces::detail {
template <class T>
std::string format_value(const T& v) {
  if constexpr (std::is_same_v<T, bool>)
    return v ? "true" : "false";
  else if constexpr (fmt::is_formattable<T>::value)
    return fmt::format("{}", v);
  else
    return "<value>";
}
} // namespace ces::detail

template <class T>
struct fmt::formatter<ces::prob<T>> {
  constexpr auto parse(fmt::format_parse_context& ctx) { return ctx.begin(); }
  template <class Ctx>
  auto format(const ces::prob<T>& x, Ctx& ctx) const {
    auto out = ctx.out();
    if (x.is_exact()) {
      out = fmt::format_to(out, "{{");
      const auto atoms = ces::support(x);
      for (std::size_t i = 0; i < atoms.size(); ++i)
        out = fmt::format_to(out, "{}{{{}, {:.12g}}}", i ? ", " : "",
                             ces::detail::format_value(atoms[i].first), atoms[i].second);
      return fmt::format_to(out, "}}");
    }
    if constexpr (std::is_arithmetic_v<T>)
      return fmt::format_to(out, "{{mean: {:.6g}, sd: {:.6g}, samples: {}}}", ces::mean(x),
                            ces::stddev(x), x.size());
    else if constexpr (std::is_same_v<T, std::vector<double>>)
      return fmt::format_to(out, "{{mean: [{:.6g}], samples: {}}}", fmt::join(ces::mean(x), ", "),
                            x.size());
    else
      return fmt::format_to(out, "{{samples: {}}}", x.size());
  }
};

namespace ces {
template <class T>
std::ostream& operator<<(std::ostream& os, const prob<T>& x) {
  return os << fmt::format("{}", x);
}
} // namespace ces
