// multiply() of an exact value by any other (multiply_strategies.hpp): the exact side's atoms,
// each weighted by the other side's density there (its exact density when it carries one, its
// kernel density estimate otherwise); the result stays exact. No common support: ces::error.
#include <ces/engine.hpp>

#include <cmath>
#include <vector>

#include "core/density.hpp"
#include "core/multiply_strategies.hpp"

namespace ces::detail {
namespace {

template <class T, class Density>
prob<T> atoms_by_density(const prob<T>& atoms, const Density& log_q) {
  std::vector<T> v;
  std::vector<double> lw;
  for (std::size_t i = 0; i < atoms.size(); ++i) {
    const double l = std::log(atoms.weight(i)) + log_q(atoms.values()[i]);
    if (l > neg_inf) {
      v.push_back(atoms.values()[i]);
      lw.push_back(l);
    }
  }
  if (v.empty() || !weights_from_logs(lw)) throw_no_common_support("multiply");
  return prob<T>::from_weighted_atoms(std::move(v), std::move(lw));
}

} // namespace

prob<double> exact_by_density(const prob<double>& atoms, const prob<double>& other) {
  prob<double> r = atoms_by_density(atoms, log_density_of(other));
  if (atoms.scores() || other.scores()) {
    std::vector<std::uint32_t> kept;
    for (std::size_t i = 0, j = 0; i < atoms.size() && j < r.size(); ++i)
      if (atoms.values()[i] == r.values()[j]) {
        kept.push_back(static_cast<std::uint32_t>(i));
        ++j;
      }
    r.set_scores(add_scores(gather_scores(atoms.scores(), kept), kde_scores(other, r.values())));
  }
  return r;
}

prob<std::vector<double>> exact_by_density(const prob<std::vector<double>>& atoms,
                                           const prob<std::vector<double>>& other) {
  return atoms_by_density(atoms, log_density_of(other));
}

} // namespace ces::detail
