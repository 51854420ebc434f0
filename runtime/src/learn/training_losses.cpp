// Training losses per net (ces/training_losses.hpp): a pending loss per train() call, added to
// the nets its gradient step updates, summed until a robot takes them for its trace.
#include <ces/training_losses.hpp>

#include <map>

namespace ces {

namespace {
struct loss_sum {
  double loss = 0;
  long calls = 0;
};
std::map<std::string, loss_sum>& sums() {
  // The cycle's losses of every net of the process, read by the trace once per cycle.
  static std::map<std::string, loss_sum> s;
  return s;
}
double pending = 0;
bool have_pending = false;
} // namespace

std::vector<net_loss> take_training_losses() {
  std::vector<net_loss> out;
  for (const auto& [net, s] : sums()) out.push_back({net, s.loss, s.calls});
  sums().clear();
  return out;
}

namespace detail {
void note_training_loss(double loss) noexcept {
  pending = loss;
  have_pending = true;
}
void attribute_training_loss(const std::string& net) {
  if (!have_pending) return;
  auto& s = sums()[net];
  s.loss += pending;
  ++s.calls;
}
void end_training_step() noexcept {
  have_pending = false;
  pending = 0;
}
} // namespace detail

} // namespace ces
